#include "apps/study/CrackedPlateSolver.h"

#include "apps/commands/FemRunner.h"
#include "apps/scene/CouplingSection.h"
#include "apps/scene/DsemSection.h"
#include "apps/scene/FemSection.h"
#include "apps/scene/Scene.h"
#include "coupling/HybridProblem.h"
#include "coupling/HybridStaticSolver.h"
#include "dsem/base/InputError.h"
#include "dsem/base/Stopwatch.h"
#include "fem/RegionSelection.h"
#include "fem/SolidMechanicsProblem.h"
#include "fem/StaticSolver.h"

#include <cmath>
#include <sstream>

namespace dsemfem
{
  namespace
  {
    std::string number(double v)
    {
      std::ostringstream s;
      s.precision(17);
      s << v;
      return s.str();
    }

    // The overrides every run shares: material, quarter geometry, supports, load, probes.
    std::vector<std::string> common_overrides(const CrackRefinementParameters &p, double cell_size, unsigned int degree)
    {
      const double a = 0.5 * p.length, b = 0.5 * p.width, t = p.thickness, tip = b - 0.5 * p.crack_length;
      // The grip pull that would give the far-field stress without the crack; the opening is
      // scaled by the stress actually reached, so the value only sets the magnitude.
      const double pull = p.far_field_stress * a / p.young_modulus;
      const long nx = std::lround(a / cell_size), ny = std::lround(b / cell_size);
      return {"title = study crack-refinement: quarter of a centre-cracked plate in tension",
              "Material/Young modulus = " + number(p.young_modulus),
              "Material/Poisson ratio = " + number(p.poisson_ratio),
              "Material/density = " + number(p.density),
              "Material/plasticity = none",
              "Geometry/origin = 0, 0, 0",
              "Geometry/size = " + number(a) + ", " + number(b) + ", " + number(t),
              "Geometry/cracks = ",
              "Boundary conditions/constraints = x- : fixed y z; x- : displacement x = -" + number(pull) +
                "*t; box(" + number(a) + ", 0, 0, " + number(a) + ", " + number(tip) + ", " + number(t) +
                ") : fixed x; y+ : fixed y",
              "Loads/pressure = ",
              "Analysis/type = static",
              "Analysis/end time = 1",
              "Analysis/load steps = 1",
              "Output/probes = crack_centre : point(" + number(a) + ", " + number(b) + ", " + number(0.5 * t) + ")",
              "Output/reactions = grip : x-",
              "FEM/degree = " + std::to_string(degree),
              "FEM/subdivisions = " + std::to_string(nx) + ", " + std::to_string(ny) + ", 1",
              "FEM/linear solver = direct"};
    }
  } // namespace

  struct CrackedPlateSolver::Fem
  {
    std::unique_ptr<fem::SolidMechanicsProblem> problem;
  };

  struct CrackedPlateSolver::Hybrid
  {
    std::unique_ptr<coupling::HybridProblem> problem;
    std::unique_ptr<coupling::HybridStaticSolver> solver;
  };

  std::string CrackedPlateSolver::scene_file()
  {
    return std::string(DSEMFEM_SOURCE_DIR) + "/data/scenes/hybrid_cracked_plate.prm";
  }

  std::unique_ptr<Scene> CrackedPlateSolver::read_scene(const std::vector<std::string> &overrides)
  {
    auto scene = std::make_unique<Scene>();
    scene->read(scene_file(), overrides);
    return scene;
  }

  std::vector<std::string> CrackedPlateSolver::fem_overrides(const CrackRefinementParameters &p, double cell_size,
                                                             unsigned int degree)
  {
    auto o = common_overrides(p, cell_size, degree);
    o.push_back("modules = fem");
    return o;
  }

  std::vector<std::string> CrackedPlateSolver::hybrid_overrides(const CrackRefinementParameters &p,
                                                                unsigned int layers, const std::string &rule)
  {
    auto o = common_overrides(p, p.fe_cell_size, p.fe_degree);
    const double a = 0.5 * p.length, b = 0.5 * p.width, t = p.thickness, tip = b - 0.5 * p.crack_length;
    o.insert(o.end(), {"modules = hybrid", "DSEM/layers = " + std::to_string(layers), "DSEM/boundary rule = " + rule,
                       "DSEM/convention = centres",
                       "Coupling/dsem region = box(" + number(a - p.patch_depth) + ", " + number(tip - p.patch_margin) +
                         ", 0, " + number(a) + ", " + number(b) + ", " + number(t) + ")",
                       "Coupling/overlap width = " + number(p.overlap_cells * p.fe_cell_size),
                       "Coupling/weight profile = " + p.weight_profile,
                       "Coupling/weight floor = " + number(p.weight_floor),
                       // The small-strain partner of the linear FE: one linear solve, and the
                       // reference (linear FEM) solves the same linear problem.
                       "Coupling/lattice kinematics = linearised"});
    return o;
  }

  CrackedPlateSolver::CrackedPlateSolver(const CrackRefinementParameters &parameters, const Scene &scene)
    : parameters_(parameters)
  {
    const dsem::Stopwatch start;
    const fem::FemSettings fem_settings = FemSection::parse(scene.prm(), scene.file_name());
    FemRunner::limit_blas_threads();
    if (scene.modules().coupling)
      {
        hybrid_ = std::make_unique<Hybrid>();
        hybrid_->problem = std::make_unique<coupling::HybridProblem>(
          scene.model(), fem_settings, DsemSection::parse(scene.prm()), CouplingSection::parse(scene.prm()),
          MPI_COMM_WORLD);
        hybrid_->solver = std::make_unique<coupling::HybridStaticSolver>(*hybrid_->problem,
                                                                         coupling::HybridStaticSolver::Lattice::linearised);
        result_.fem_dofs = hybrid_->problem->fem().n_dofs();
        result_.spheres = hybrid_->problem->dsem().n_spheres();
        result_.unknowns = hybrid_->solver->n_unknowns();
      }
    else
      {
        fem_ = std::make_unique<Fem>();
        fem_->problem = std::make_unique<fem::SolidMechanicsProblem>(scene.model(), fem_settings, MPI_COMM_WORLD);
        fem_->problem->setup();
        result_.fem_dofs = fem_->problem->n_dofs();
        result_.unknowns = result_.fem_dofs;
      }
    result_.setup_s = start.seconds();
  }

  CrackedPlateSolver::~CrackedPlateSolver() = default;

  bool CrackedPlateSolver::hybrid() const { return hybrid_ != nullptr; }

  CrackedPlateSolver::Result CrackedPlateSolver::solve()
  {
    const CrackRefinementParameters &p = parameters_;
    const double a = 0.5 * p.length, b = 0.5 * p.width, t = p.thickness, tip = b - 0.5 * p.crack_length;
    dsem::Region grip = dsem::Region::parse("x-");
    const dsem::Stopwatch start;
    double reaction = 0;
    // Crack centre first, then the profile from the tip to the centre (mid-plane of the face).
    std::vector<std::array<double, 3>> points{{{a, b, 0.5 * t}}};
    for (unsigned int i = 0; i < p.profile_points; ++i)
      points.push_back({{a, tip + (b - tip) * i / (p.profile_points - 1), 0.5 * t}});
    std::vector<std::array<double, 3>> u;
    if (hybrid_)
      {
        hybrid_->solver->solve(1.0);
        coupling::HybridProblem &h = *hybrid_->problem;
        const fem::RegionSelection supports(grip, h.fem(), "Output/reactions", false);
        reaction = h.fem().reaction_force(supports)[0] + hybrid_->solver->lattice_reaction(h.spheres_in(grip))[0];
        u = h.displacement_at(points);
      }
    else
      {
        fem::StaticSolver solver(*fem_->problem);
        solver.advance_to(1.0);
        const fem::RegionSelection supports(grip, *fem_->problem, "Output/reactions", false);
        reaction = fem_->problem->reaction_force(supports)[0];
        std::vector<dealii::Point<3>> q;
        for (const auto &x : points)
          q.emplace_back(x[0], x[1], x[2]);
        for (const auto &v : fem_->problem->displacement_at(q))
          u.push_back({{v[0], v[1], v[2]}});
      }
    result_.solve_s = start.seconds();
    // The quarter carries half of the section: sigma = |R_x| / (width / 2 * t).
    result_.far_field_stress = std::abs(reaction) / (b * t);
    const double scale = p.far_field_stress / result_.far_field_stress;
    // The face x = length/2 of the quarter moves to -x where it is free: opening = -2 u_x.
    result_.cod = -2 * u[0][0] * scale;
    result_.profile_y.clear();
    result_.profile_opening.clear();
    for (std::size_t i = 1; i < points.size(); ++i)
      {
        result_.profile_y.push_back(points[i][1]);
        result_.profile_opening.push_back(-2 * u[i][0] * scale);
      }
    return result_;
  }
} // namespace dsemfem
