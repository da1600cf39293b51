#include "apps/report/FemPlateSolver.h"

#include "apps/commands/FemRunner.h"
#include "apps/scene/FemSection.h"
#include "apps/scene/Scene.h"
#include "dsem/base/InputError.h"
#include "dsem/base/Stopwatch.h"
#include "fem/FemPostProcessor.h"
#include "fem/RegionSelection.h"
#include "fem/SolidMechanicsProblem.h"
#include "fem/StaticSolver.h"

#include <cmath>
#include <sstream>

namespace dsemfem
{
  struct FemPlateSolver::Saved
  {
    fem::SolidMechanicsProblem::VectorType solution;
  };


  FemPlateSolver::FemPlateSolver(const Scene &scene, const PlateBendingBenchmark &benchmark, bool quarter)
    : benchmark_(benchmark), quarter_(quarter)
  {
    const dsem::Stopwatch start;
    settings_ = FemSection::parse(scene.prm(), scene.file_name());
    if (!settings_.mesh_file.empty() || settings_.mesh_distortion != 0)
      throw dsem::InputError("FEM/mesh file", settings_.mesh_file,
                             "empty, and no mesh distortion: the report compares on the box mesh of the plate");
    FemRunner::limit_blas_threads();
    problem_ = std::make_unique<fem::SolidMechanicsProblem>(scene.model(), settings_, MPI_COMM_WORLD);
    problem_->setup();
    post_ = std::make_unique<fem::FemPostProcessor>(*problem_);
    setup_seconds_ = start.seconds();
  }

  FemPlateSolver::~FemPlateSolver() = default;

  std::string FemPlateSolver::label() const
  {
    const unsigned int f = 1u << settings_.n_global_refinements, q = quarter_ ? 2 : 1;
    std::ostringstream s;
    s << settings_.subdivisions[0] * f * q << "x" << settings_.subdivisions[1] * f * q << "x"
      << settings_.subdivisions[2] * f << " Q" << settings_.degree << (quarter_ ? " (quarter)" : "");
    return s.str();
  }

  unsigned long FemPlateSolver::n_dofs() const { return problem_->n_dofs(); }
  unsigned long FemPlateSolver::n_cells() const { return problem_->triangulation().n_global_active_cells(); }

  void FemPlateSolver::solve(dsem::RunFolder &folder, unsigned int n_line_points,
                             const std::filesystem::path &fields_directory, const std::string &fields_name)
  {
    fem::StaticSolver solver(*problem_);
    benchmark_.run_load_steps(
      folder, "FEM " + label(), [&](double t) { return solver.advance_to(t).n_newton_iterations; },
      [&](double t) -> const PlateMeasurement & {
        post_->update();
        measurements_.push_back(measure(benchmark_.pressure_at(t), n_line_points));
        saved_.push_back(std::make_unique<Saved>(Saved{problem_->solution()}));
        if (!fields_directory.empty())
          post_->write_fields(fields_directory, fields_name, t);
        return measurements_.back();
      },
      solve_seconds_, newton_iterations_);
  }

  PlateMeasurement FemPlateSolver::measure(double pressure, unsigned int n_line_points)
  {
    PlateMeasurement m;
    m.pressure = pressure;
    for (unsigned int l = 0; l < 2; ++l)
      {
        m.line_points[l] = benchmark_.line_points(l, n_line_points, benchmark_.top_z());
        m.line_displacements[l] = displacements_now(m.line_points[l]);
      }
    const double x = benchmark_.section_x();
    // Nodal forces are in exact discrete equilibrium; the stress quadrature is the fallback for
    // planes inside cells. Both give the force of the positive side on the negative side.
    const dealii::Tensor<1, 3> q = post_->plane_on_cell_faces(0, x) ? post_->section_force_from_nodal_forces(0, x)
                                                                    : post_->section_force(0, x);
    m.section_shear = -q[2] * (quarter_ ? 2 : 1); // the quarter carries half of the section
    dsem::Region all;
    all.kind = dsem::Region::Kind::all;
    all.text = "all";
    const fem::RegionSelection supports(all, *problem_, "Output/reactions", false);
    m.reaction_z = problem_->reaction_force(supports)[2] * (quarter_ ? 4 : 1);

    const unsigned int f = (1u << settings_.n_global_refinements) * (quarter_ ? 2 : 1);
    const double dx = benchmark_.length_x() / (settings_.subdivisions[0] * f);
    const double dy = benchmark_.length_y() / (settings_.subdivisions[1] * f);
    std::vector<std::array<double, 3>> cells;
    for (const auto &cell : post_->cell_plasticity())
      cells.push_back({{cell.centre[0], cell.centre[1], cell.max_plastic_strain}});
    m.add_cell_columns(cells, benchmark_.origin(), dx, dy);
    if (quarter_)
      {
        // The other three quadrants by symmetry.
        const auto &o = benchmark_.origin();
        const double a = benchmark_.length_x(), b = benchmark_.length_y();
        const std::size_t n = m.plastic_columns.size();
        for (std::size_t i = 0; i < n; ++i)
          {
            const PlateMeasurement::PlasticColumn c = m.plastic_columns[i];
            const double x = c.x - o[0], y = c.y - o[1];
            m.plastic_columns.push_back({o[0] + a - x, c.y, dx, dy, c.plastic_strain});
            m.plastic_columns.push_back({c.x, o[1] + b - y, dx, dy, c.plastic_strain});
            m.plastic_columns.push_back({o[0] + a - x, o[1] + b - y, dx, dy, c.plastic_strain});
          }
      }
    return m;
  }

  std::vector<FemPlateSolver::Point> FemPlateSolver::displacements_now(const std::vector<Point> &points) const
  {
    std::vector<dealii::Point<3>> p;
    std::vector<std::array<double, 2>> signs(points.size());
    for (std::size_t i = 0; i < points.size(); ++i)
      {
        const Point x = to_quarter(points[i], signs[i]);
        p.emplace_back(x[0], x[1], x[2]);
      }
    const auto u = problem_->displacement_at(p);
    std::vector<Point> out;
    for (std::size_t i = 0; i < u.size(); ++i)
      out.push_back({{signs[i][0] * u[i][0], signs[i][1] * u[i][1], u[i][2]}});
    return out;
  }

  FemPlateSolver::Point FemPlateSolver::to_quarter(const Point &x, std::array<double, 2> &sign) const
  {
    Point q = x;
    sign = {{1.0, 1.0}};
    if (!quarter_)
      return q;
    const auto &o = benchmark_.origin();
    const double mid[2] = {o[0] + 0.5 * benchmark_.length_x(), o[1] + 0.5 * benchmark_.length_y()};
    for (int d = 0; d < 2; ++d)
      if (x[d] > mid[d])
        q[d] = 2 * mid[d] - x[d], sign[d] = -1.0;
    return q;
  }

  std::vector<FemPlateSolver::Point> FemPlateSolver::displacements(std::size_t i, const std::vector<Point> &points)
  {
    problem_->set_solution(saved_.at(i)->solution);
    return displacements_now(points);
  }
} // namespace dsemfem
