#include "apps/report/DsemPlateSolver.h"

#include "apps/scene/DsemSection.h"
#include "apps/scene/Scene.h"
#include "dsem/base/Stopwatch.h"
#include "dsem/io/LatticeProbe.h"
#include "dsem/io/XdmfPointWriter.h"
#include "dsem/solvers/StaticNewtonSolver.h"
#include "dsem/system/DsemSystem.h"

#include <cmath>

namespace dsemfem
{
  namespace
  {
    // Positions along `axis` of the lattice's sphere planes.
    std::vector<double> plane_positions(const dsem::CubicLattice &lattice, int axis)
    {
      std::vector<double> x;
      for (int i = 0; i < lattice.n()[axis]; ++i)
        x.push_back(lattice.first_centre()[axis] + i * lattice.spacing());
      return x;
    }
  } // namespace

  DsemPlateSolver::DsemPlateSolver(const Scene &scene, const PlateBendingBenchmark &benchmark)
    : benchmark_(benchmark)
  {
    const dsem::Stopwatch start;
    system_ = std::make_unique<dsem::DsemSystem>(scene.model(), DsemSection::parse(scene.prm()));
    setup_seconds_ = start.seconds();
  }

  DsemPlateSolver::~DsemPlateSolver() = default;

  std::size_t DsemPlateSolver::n_spheres() const { return system_->n_spheres(); }
  unsigned int DsemPlateSolver::n_layers() const { return unsigned(system_->lattice().n()[2]); }
  double DsemPlateSolver::radius() const { return system_->lattice().radius(); }
  const dsem::DsemSettings &DsemPlateSolver::settings() const { return system_->settings(); }

  double DsemPlateSolver::boundary_fraction() const
  {
    std::size_t n = 0;
    for (std::size_t s = 0; s < system_->n_spheres(); ++s)
      n += system_->lattice().n_neighbours(s) < 18;
    return double(n) / double(system_->n_spheres());
  }

  void DsemPlateSolver::solve(dsem::RunFolder &folder, const std::filesystem::path &fields_directory,
                              const std::string &name)
  {
    const dsem::DsemSystem &s = *system_;
    const dsem::CubicLattice &lattice = s.lattice();
    const dsem::LatticeProbe probe(s);
    dsem::StaticNewtonSolver solver(*system_);
    dsem::VectorField u(s.n_spheres());

    std::vector<std::size_t> supported;
    for (std::size_t i = 0; i < s.n_spheres(); ++i)
      if (s.is_constrained(3 * i) || s.is_constrained(3 * i + 1) || s.is_constrained(3 * i + 2))
        supported.push_back(i);
    // Lines through the sphere columns of the top layer (trilinear in between, e.g. y = a/2
    // between two planes in the filled convention).
    const double z_top = lattice.first_centre()[2] + (lattice.n()[2] - 1) * lattice.spacing();
    std::array<std::vector<PlateMeasurement::Point>, 2> lines;
    for (const double x : plane_positions(lattice, 0))
      lines[0].push_back({{x, benchmark_.line_I_y(), z_top}});
    for (const double y : plane_positions(lattice, 1))
      lines[1].push_back({{benchmark_.line_II_x(), y, z_top}});
    // The section x = a/4: a cut between two sphere planes; when x = a/4 is itself a sphere
    // plane, the mean of the cuts on either side (second-order in L, like the plane itself).
    const double L = lattice.spacing(), x_cut = benchmark_.section_x();
    const double plane = (x_cut - lattice.first_centre()[0]) / L;
    const bool on_plane = std::abs(plane - std::round(plane)) < 1e-6;
    const std::vector<double> cuts = on_plane ? std::vector<double>{x_cut - 0.5 * L, x_cut + 0.5 * L}
                                              : std::vector<double>{x_cut};

    std::unique_ptr<dsem::XdmfPointWriter> fields;
    std::vector<double> positions;
    if (!fields_directory.empty())
      {
        fields = std::make_unique<dsem::XdmfPointWriter>(fields_directory, name);
        for (std::size_t i = 0; i < s.n_spheres(); ++i)
          for (const double x : lattice.reference_position(i))
            positions.push_back(x);
      }

    benchmark_.run_load_steps(
      folder, "DSEM " + name, [&](double t) { return solver.solve(t, u).iterations; },
      [&](double t) -> const PlateMeasurement & {
        PlateMeasurement m;
        m.pressure = benchmark_.pressure_at(t);
        for (unsigned int l = 0; l < 2; ++l)
          {
            m.line_points[l] = lines[l];
            m.line_displacements[l] = probe.displacement_at(u, lines[l]);
          }
        for (const double x : cuts)
          m.section_shear += probe.section_force(u, solver.state(), 0, x, 1).total[2] / double(cuts.size());
        m.reaction_z = solver.reaction(t, u, supported)[2];
        m.add_lattice_columns(probe.plastic_columns(solver.state(), 2), lattice.first_centre(), lattice.n()[0], L);
        measurements_.push_back(std::move(m));
        if (fields)
          {
            const std::vector<double> displacement = u.interleaved();
            fields->begin_step(t, positions.data(), s.n_spheres());
            fields->add_field("displacement", dsem::FieldKind::vector, displacement.data());
            if (!solver.state().equivalent_plastic_strain.empty())
              fields->add_field("equivalent_plastic_strain", dsem::FieldKind::scalar,
                                solver.state().equivalent_plastic_strain.data());
            fields->end_step();
          }
        return measurements_.back();
      },
      solve_seconds_, newton_iterations_);
  }
} // namespace dsemfem
