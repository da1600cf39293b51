#include "apps/report/HybridPlateSolver.h"

#include "apps/scene/CouplingSection.h"
#include "apps/scene/DsemSection.h"
#include "apps/scene/FemSection.h"
#include "apps/scene/Scene.h"
#include "coupling/HybridProblem.h"
#include "coupling/HybridStaticSolver.h"
#include "dsem/base/InputError.h"
#include "dsem/base/Stopwatch.h"
#include "dsem/io/LatticeProbe.h"
#include "fem/FemPostProcessor.h"
#include "fem/RegionSelection.h"

#include <cmath>
#include <sstream>

namespace dsemfem
{
  std::vector<std::string> HybridPlateSolver::overrides(const PlateBendingBenchmark &b, double patch_fraction,
                                                        unsigned int n_cells, unsigned int layers)
  {
    const auto &o = b.origin();
    const double a = b.length_x(), c = b.length_y(), t = b.thickness();
    const double lo = 0.5 * (1 - patch_fraction), hi = 0.5 * (1 + patch_fraction);
    std::ostringstream region, overlap;
    region.precision(17);
    overlap.precision(17);
    region << "Coupling/dsem region = box(" << o[0] + lo * a << ", " << o[1] + lo * c << ", " << o[2] << ", "
           << o[0] + hi * a << ", " << o[1] + hi * c << ", " << o[2] + t << ")";
    overlap << "Coupling/overlap width = " << 2 * a / n_cells;
    return {"modules = hybrid",
            region.str(),
            overlap.str(),
            "Coupling/weight profile = linear",
            "Coupling/weight floor = 0.05",
            "Coupling/lattice kinematics = nonlinear",
            // The FEM reference's Newton tolerance; near collapse the j2 lattice's Newton-Krylov
            // stalls just above 1e-10.
            "Coupling/tolerance = 1e-8",
            "Coupling/max iterations = 50",
            "FEM/subdivisions = " + std::to_string(n_cells) + ", " + std::to_string(n_cells) + ", 2",
            "FEM/sample lines = ",
            "FEM/sections = ",
            "Output/probes = ",
            "DSEM/layers = " + std::to_string(layers),
            "DSEM/boundary rule = calibrated",
            "DSEM/convention = centres"};
  }

  HybridPlateSolver::HybridPlateSolver(const Scene &scene, const PlateBendingBenchmark &benchmark)
    : benchmark_(benchmark)
  {
    const dsem::Stopwatch start;
    const fem::FemSettings fem_settings = FemSection::parse(scene.prm(), scene.file_name());
    const dsem::DsemSettings dsem_settings = DsemSection::parse(scene.prm());
    const coupling::CouplingSettings settings = CouplingSection::parse(scene.prm());
    problem_ = std::make_unique<coupling::HybridProblem>(scene.model(), fem_settings, dsem_settings, settings,
                                                         MPI_COMM_WORLD);
    solver_ = std::make_unique<coupling::HybridStaticSolver>(
      *problem_, settings.linearised_lattice ? coupling::HybridStaticSolver::Lattice::linearised
                                             : coupling::HybridStaticSolver::Lattice::nonlinear);
    setup_seconds_ = start.seconds();
  }

  HybridPlateSolver::~HybridPlateSolver() = default;

  unsigned long HybridPlateSolver::n_unknowns() const { return solver_->n_unknowns(); }
  std::size_t HybridPlateSolver::n_spheres() const { return problem_->dsem().n_spheres(); }
  unsigned long HybridPlateSolver::n_fem_dofs() const { return problem_->fem().n_dofs(); }

  void HybridPlateSolver::solve(dsem::RunFolder &folder, unsigned int n_line_points)
  {
    benchmark_.run_load_steps(
      folder, "hybrid", [&](double t) { return solver_->solve(t).iterations; },
      [&](double t) -> const PlateMeasurement & {
        measurements_.push_back(measure(benchmark_.pressure_at(t), n_line_points));
        return measurements_.back();
      },
      solve_seconds_, newton_iterations_);
  }

  PlateMeasurement HybridPlateSolver::measure(double pressure, unsigned int n_line_points)
  {
    coupling::HybridProblem &p = *problem_;
    PlateMeasurement m;
    m.pressure = pressure;
    for (unsigned int l = 0; l < 2; ++l)
      {
        m.line_points[l] = benchmark_.line_points(l, n_line_points, benchmark_.top_z());
        m.line_displacements[l] = p.displacement_at(m.line_points[l]);
      }
    const double x = benchmark_.section_x();
    if (p.weights().zone({{x, benchmark_.line_I_y(), benchmark_.top_z()}}) != coupling::OverlapWeights::Zone::fem)
      throw dsem::InputError("Coupling/dsem region", "(the report's patch)",
                             "a patch with its overlap clear of the section x = a/4");
    fem::FemPostProcessor post(p.fem());
    post.update();
    m.section_shear = -post.section_force_from_nodal_forces(0, x)[2];
    dsem::Region all;
    all.kind = dsem::Region::Kind::all;
    all.text = "all";
    const fem::RegionSelection supports(all, p.fem(), "Output/reactions", false);
    m.reaction_z = p.fem().reaction_force(supports)[2] + solver_->lattice_reaction(p.spheres_in(all))[2];

    // Plastic zone: FE columns outside the DSEM core, lattice columns inside the DSEM region.
    std::vector<std::array<double, 3>> cells;
    for (const auto &cell : post.cell_plasticity())
      if (p.weights().zone({{cell.centre[0], cell.centre[1], cell.centre[2]}}) != coupling::OverlapWeights::Zone::core)
        cells.push_back({{cell.centre[0], cell.centre[1], cell.max_plastic_strain}});
    m.add_cell_columns(cells, benchmark_.origin(), benchmark_.length_x() / p.fem().settings().subdivisions[0],
                       benchmark_.length_y() / p.fem().settings().subdivisions[1]);
    if (!solver_->lattice_state().empty())
      {
        const dsem::CubicLattice &lattice = p.dsem().lattice();
        m.add_lattice_columns(dsem::LatticeProbe(p.dsem()).plastic_columns(solver_->lattice_state(), 2),
                              lattice.first_centre(), lattice.n()[0], lattice.spacing());
      }
    return m;
  }
} // namespace dsemfem
