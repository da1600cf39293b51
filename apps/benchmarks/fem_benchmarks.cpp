// fem_benchmarks: the FEM module's long validation runs and performance figures (the numbers of
// docs/fem.md). The ctest tests run small versions of the same problems; these runs refine them.
//
// How to run:
//   build/bin/fem_benchmarks                    every benchmark (about 10 minutes on 2 cores)
//   build/bin/fem_benchmarks plates solvers     some of them
//   build/bin/fem_benchmarks --list             names and what they measure
//   build/bin/fem_benchmarks --json FILE ...    also write the figures as JSON
//
// Sample run:
//   $ build/bin/fem_benchmarks cantilever
//   cantilever: narrow beam, root = symmetry plane, tip moved 8 mm
//     mesh 20x1x4   P/Pc = 1.0247  ...
#include "dsem/base/Stopwatch.h"
#include "dsem/model/Model.h"
#include "fem/ExplicitDynamics.h"
#include "fem/FemPostProcessor.h"
#include "fem/LinearSolver.h"
#include "fem/SolidMechanicsProblem.h"
#include "fem/StaticSolver.h"

#include <deal.II/base/mpi.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdarg>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <string>
#include <vector>

namespace
{
  using dealii::Point;
  using fem::FemSettings;
  using fem::SolidMechanicsProblem;


  // ---- models (the same as the tests build) -----------------------------------------------------

  void fix(dsem::Model &m, const std::string &region, std::array<bool, 3> components)
  {
    dsem::Constraint c;
    c.region = dsem::Region::parse(region);
    c.components = components;
    for (auto &v : c.value)
      v = dsem::TimeFunction::constant(0.0);
    m.constraints.push_back(c);
  }

  dsem::Model steel()
  {
    dsem::Model m;
    m.material.young_modulus = 200e9;
    m.material.poisson_ratio = 0.3;
    m.material.yield_stress = 250e6;
    return m;
  }

  double rigidity(double t) { return 200e9 * t * t * t / (12 * (1 - 0.09)); }

  // Clamped (or simply supported) square plate a x a x t under q on z+; quarter model when asked.
  dsem::Model plate(double a, double t, double q, bool clamped, bool quarter)
  {
    dsem::Model m = steel();
    m.geometry.size = {{quarter ? a / 2 : a, quarter ? a / 2 : a, t}};
    if (quarter)
      {
        fix(m, "x-", {{true, false, false}});
        fix(m, "y-", {{false, true, false}});
      }
    else
      {
        fix(m, "x-", {{true, true, true}});
        fix(m, "y-", {{true, true, true}});
      }
    fix(m, "x+", {{clamped, true, true}});
    fix(m, "y+", {{true, clamped, true}});
    dsem::PressureLoad p;
    p.face = dsem::Region::parse("z+");
    p.value = dsem::TimeFunction{"q t", [q](double s) { return q * s; }};
    m.loads.pressures.push_back(p);
    m.output.reactions.push_back({"supports", dsem::Region::parse("all")});
    return m;
  }

  double navier_with_shear(double a, double t, double q)
  {
    const double D = rigidity(t), G = 200e9 / 2.6, kappa = 5.0 / 6;
    double w = 0;
    for (int m = 1; m < 600; m += 2)
      for (int n = 1; n < 600; n += 2)
        {
          const double alpha2 = (m * m + n * n) * M_PI * M_PI / (a * a);
          const double sign = (((m - 1) / 2 + (n - 1) / 2) % 2) ? -1.0 : 1.0;
          w += sign * 16 * q / (M_PI * M_PI * m * n) * (1 / (D * alpha2 * alpha2) + 1 / (kappa * G * t * alpha2));
        }
    return w;
  }

  FemSettings mesh(unsigned int nx, unsigned int ny, unsigned int nz)
  {
    FemSettings s;
    s.subdivisions = {{nx, ny, nz}};
    return s;
  }

  std::string mesh_name(const FemSettings &s)
  {
    return std::to_string(s.subdivisions[0]) + "x" + std::to_string(s.subdivisions[1]) + "x" +
           std::to_string(s.subdivisions[2]);
  }

  bool root() { return dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0; }

  void print(const char *format, ...) __attribute__((format(printf, 1, 2)));
  void print(const char *format, ...)
  {
    if (!root())
      return;
    va_list arguments;
    va_start(arguments, format);
    std::vprintf(format, arguments);
    va_end(arguments);
    std::fflush(stdout);
  }

  // ---- benchmarks --------------------------------------------------------------------------------

  nlohmann::json plates()
  {
    nlohmann::json out = nlohmann::json::array();
    print("plates: centre deflection, Q2 (B-bar), 2 cells through the thickness\n");
    // The issue-10 plate: clamped 120 x 6 mm at 1 MPa, full model, and its section x = a/4.
    for (const unsigned int n : {12u, 24u, 48u})
      {
        const dsem::Stopwatch start;
        const dsem::Model m = plate(0.12, 0.006, 1e6, true, false);
        SolidMechanicsProblem p(m, mesh(n, n, 2), MPI_COMM_WORLD);
        p.setup();
        fem::StaticSolver(p).advance_to(1.0);
        const double w = -p.displacement_at({Point<3>(0.06, 0.06, 0.003)})[0][2];
        fem::FemPostProcessor post(p);
        post.update();
        const double quadrature = post.section_force(0, 0.03)[2];
        const double nodal = post.plane_on_cell_faces(0, 0.03) ? post.section_force_from_nodal_forces(0, 0.03)[2] : NAN;
        const double ratio = w / (0.00126 * 1e6 * std::pow(0.12, 4) / rigidity(0.006));
        print("  clamped a/t = 20, full %-9s %7u DoFs  w/w_K = %.5f  section x = a/4: quadrature %.1f N, nodal %.1f N  (%.1f s)\n",
              mesh_name(mesh(n, n, 2)).c_str(), p.n_dofs(), ratio, quadrature, nodal, start.seconds());
        out.push_back({{"case", "clamped a/t=20 full"}, {"mesh", mesh_name(mesh(n, n, 2))}, {"dofs", p.n_dofs()},
                       {"w_over_kirchhoff", ratio}, {"section_quadrature_N", quadrature}, {"section_nodal_N", nodal},
                       {"time_s", start.seconds()}});
      }
    // Thin clamped plates against 0.00126 q a^4 / D, simply supported against Navier + shear.
    struct Case
    {
      double t;
      bool clamped;
      std::vector<unsigned int> n;
    };
    for (const Case &c : {Case{0.0024, true, {16, 24, 48}}, Case{0.0012, true, {16, 24, 48}}, Case{0.006, false, {8, 16, 32}}})
      for (const unsigned int n : c.n)
        {
          const dsem::Stopwatch start;
          const double q = 1e4;
          const dsem::Model m = plate(0.12, c.t, q, c.clamped, true);
          SolidMechanicsProblem p(m, mesh(n, n, 2), MPI_COMM_WORLD);
          p.setup();
          fem::StaticSolver(p).advance_to(1.0);
          const double w = -p.displacement_at({Point<3>(0, 0, c.t / 2)})[0][2];
          const double reference =
            c.clamped ? 0.00126 * q * std::pow(0.12, 4) / rigidity(c.t) : navier_with_shear(0.12, c.t, q);
          print("  %s a/t = %3.0f, quarter %-9s %7u DoFs  w/w_ref = %.5f  (%s, %.1f s)\n",
                c.clamped ? "clamped" : "simply supported", 0.12 / c.t, mesh_name(mesh(n, n, 2)).c_str(), p.n_dofs(),
                w / reference, c.clamped ? "0.00126 q a^4/D" : "Navier + Mindlin", start.seconds());
          out.push_back({{"case", std::string(c.clamped ? "clamped" : "simply supported") + " a/t=" +
                                    std::to_string(int(std::lround(0.12 / c.t))) + " quarter"},
                         {"mesh", mesh_name(mesh(n, n, 2))},
                         {"dofs", p.n_dofs()},
                         {"w_over_reference", w / reference},
                         {"time_s", start.seconds()}});
        }
    return out;
  }

  nlohmann::json cantilever()
  {
    nlohmann::json out = nlohmann::json::array();
    print("cantilever: J2 perfect plasticity, tip moved 8 mm in 5 steps; P / (sigma_y b h^2 / 4 l)\n");
    struct Case
    {
      double b;
      bool symmetric_root;
      bool b_bar;
      unsigned int degree, nx, ny, nz;
    };
    const std::vector<Case> cases{{0.0025, true, true, 2, 20, 1, 4},  {0.0025, true, true, 2, 32, 1, 6},
                                  {0.0025, true, true, 2, 40, 2, 8},  {0.0025, true, false, 2, 20, 2, 4},
                                  {0.0025, false, true, 2, 20, 2, 4}, {0.01, true, true, 2, 20, 2, 4},
                                  {0.01, true, true, 1, 40, 4, 8},    {0.01, true, false, 1, 40, 4, 8}};
    for (const Case &c : cases)
      {
        const dsem::Stopwatch start;
        const double L = 0.1, h = 0.01;
        dsem::Model m = steel();
        m.material.plasticity = dsem::PlasticityModel::j2;
        m.geometry.size = {{L, c.b, h}};
        if (c.symmetric_root)
          {
            fix(m, "x-", {{true, false, false}});
            fix(m, "box(0, 0, 0.005, 0, 1, 0.005)", {{false, false, true}});
            fix(m, "box(0, " + std::to_string(c.b / 2) + ", 0, 0, " + std::to_string(c.b / 2) + ", 1)", {{false, true, false}});
          }
        else
          fix(m, "x-", {{true, true, true}});
        dsem::Constraint tip;
        tip.region = dsem::Region::parse("x+");
        tip.type = dsem::Constraint::Type::displacement;
        tip.components = {{false, false, true}};
        for (auto &v : tip.value)
          v = dsem::TimeFunction{"-0.008 t", [](double t) { return -0.008 * t; }};
        m.constraints.push_back(tip);
        m.output.reactions.push_back({"tip", dsem::Region::parse("x+")});
        FemSettings s = mesh(c.nx, c.ny, c.nz);
        s.degree = c.degree;
        s.b_bar = c.b_bar;
        s.newton_tolerance = 1e-10;
        SolidMechanicsProblem p(m, s, MPI_COMM_WORLD);
        p.setup();
        fem::StaticSolver solver(p);
        double previous = 0, load = 0;
        for (int k = 1; k <= 5; ++k)
          {
            solver.advance_to(k / 5.0);
            previous = load;
            load = -p.reaction_force(p.reaction_regions()[0])[2];
          }
        const double collapse = 250e6 * c.b * h * h / (4 * L);
        print("  b = %.4f m, %s root, Q%u%s %-8s P/Pc = %.4f (last step %+.2e), %u Newton iterations (%.1f s)\n", c.b,
              c.symmetric_root ? "symmetry-plane" : "fully fixed", c.degree, c.b_bar ? " B-bar" : "      ",
              mesh_name(s).c_str(), load / collapse, load / previous - 1, solver.total_newton_iterations(),
              start.seconds());
        out.push_back({{"b", c.b},
                       {"symmetric_root", c.symmetric_root},
                       {"degree", c.degree},
                       {"b_bar", c.b_bar},
                       {"mesh", mesh_name(s)},
                       {"load_over_collapse", load / collapse},
                       {"newton_iterations", solver.total_newton_iterations()},
                       {"time_s", start.seconds()}});
      }
    return out;
  }

  nlohmann::json solvers()
  {
    nlohmann::json out = nlohmann::json::array();
    print("solvers: one elastic Newton system of the clamped quarter plate (assembly, then each solver)\n");
    struct Case
    {
      double t;
      unsigned int n;
    };
    for (const Case &c : {Case{0.006, 16}, Case{0.006, 32}, Case{0.0012, 24}})
      {
        const dsem::Model m = plate(0.12, c.t, 1e6, true, true);
        FemSettings s = mesh(c.n, c.n, 2);
        s.linear_tolerance = 1e-10;
        SolidMechanicsProblem p(m, s, MPI_COMM_WORLD);
        p.setup();
        SolidMechanicsProblem::VectorType f_ext, f_int(p.locally_owned_dofs(), MPI_COMM_WORLD);
        SolidMechanicsProblem::VectorType u(p.locally_owned_dofs(), p.locally_relevant_dofs(), MPI_COMM_WORLD);
        p.external_force(1.0, f_ext);
        dsem::Stopwatch start;
        p.assemble_system(u, f_ext, p.homogeneous_constraints(), f_int);
        const double assembly = start.seconds();
        nlohmann::json entry{{"a_over_t", 0.12 / c.t}, {"mesh", mesh_name(s)}, {"dofs", p.n_dofs()},
                             {"cells", p.triangulation().n_global_active_cells()}, {"assembly_s", assembly}};
        print("  a/t = %3.0f %-9s %7u DoFs: tangent assembly %.2f s (%.0f us per cell)", 0.12 / c.t,
              mesh_name(s).c_str(), p.n_dofs(), assembly, 1e6 * assembly / p.triangulation().n_global_active_cells());
        for (const int variant : {0, 1, 2})
          {
            FemSettings t = s;
            t.linear_solver = variant == 0 ? FemSettings::LinearSolver::direct : FemSettings::LinearSolver::cg_amg;
            SolidMechanicsProblem q(m, t, MPI_COMM_WORLD);
            q.setup();
            fem::LinearSolver solver(q, variant != 2);
            SolidMechanicsProblem::VectorType x(p.locally_owned_dofs(), MPI_COMM_WORLD);
            start.restart();
            solver.solve(p.system_matrix(), x, p.system_rhs());
            const double time = start.seconds();
            const char *name = variant == 0 ? "direct" : variant == 1 ? "cg-amg" : "cg-amg-translations";
            print(", %s %.2f s", name, time);
            if (variant > 0)
              print(" (%u it)", solver.last_iterations());
            entry[name] = {{"time_s", time}, {"iterations", solver.last_iterations()}};
          }
        print("\n");
        out.push_back(entry);
      }
    return out;
  }

  nlohmann::json explicit_dynamics()
  {
    nlohmann::json out = nlohmann::json::array();
    print("explicit: undamped steps of a cantilever (l = 0.2, 10 x 10 mm), elastic (K u) and J2 (quadrature)\n");
    for (const bool plastic : {false, true})
      for (const unsigned int refinement : {1u, 2u})
        {
          dsem::Model m = steel();
          m.geometry.size = {{0.2, 0.01, 0.01}};
          m.analysis.type = dsem::Analysis::Type::dynamic;
          if (plastic)
            m.material.plasticity = dsem::PlasticityModel::j2;
          fix(m, "x-", {{true, true, true}});
          dsem::RegionForce f;
          f.region = dsem::Region::parse("x+");
          for (auto &v : f.value)
            v = dsem::TimeFunction::constant(0.0);
          f.value[2] = dsem::TimeFunction::constant(-10.0);
          m.loads.forces.push_back(f);
          const FemSettings s = mesh(20 * refinement, refinement, refinement);
          SolidMechanicsProblem p(m, s, MPI_COMM_WORLD);
          p.setup();
          fem::ExplicitDynamics dynamics(p, 0.0);
          dynamics.initialize();
          const unsigned int n_steps = 2000;
          const dsem::Stopwatch start;
          for (unsigned int k = 0; k < n_steps; ++k)
            dynamics.advance();
          const double per_step = start.seconds() / n_steps;
          print("  %s %-8s %6u DoFs: dt = %.3e s (limit %.3e), %.1f us per step, %.2f M DoF-steps/s\n",
                plastic ? "J2     " : "elastic", mesh_name(s).c_str(), p.n_dofs(), dynamics.time_step(),
                dynamics.critical_time_step(), 1e6 * per_step, p.n_dofs() / per_step / 1e6);
          out.push_back({{"plastic", plastic},
                         {"mesh", mesh_name(s)},
                         {"dofs", p.n_dofs()},
                         {"time_step_s", dynamics.time_step()},
                         {"seconds_per_step", per_step}});
        }
    return out;
  }

  struct Entry
  {
    std::string name;
    std::string description;
    std::function<nlohmann::json()> run;
  };

  const std::vector<Entry> &benchmarks()
  {
    static const std::vector<Entry> list{
      {"plates", "plate deflections against Kirchhoff / Navier + Mindlin, mesh convergence, section x = a/4", plates},
      {"cantilever", "plastic collapse load against sigma_y b h^2 / (4 l): mesh, B-bar, section shape, root", cantilever},
      {"solvers", "tangent assembly and linear solves: MUMPS vs CG + AMG with and without rotations", solvers},
      {"explicit", "explicit step cost, elastic and plastic", explicit_dynamics}};
    return list;
  }
} // namespace

int main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  std::vector<std::string> names;
  std::string json_file;
  for (int i = 1; i < argc; ++i)
    {
      const std::string a = argv[i];
      if (a == "--list" || a == "--help" || a == "-h")
        {
          for (const Entry &e : benchmarks())
            print("%-11s %s\n", e.name.c_str(), e.description.c_str());
          return 0;
        }
      if (a == "--json" && i + 1 < argc)
        json_file = argv[++i];
      else
        names.push_back(a);
    }
  nlohmann::json figures;
  for (const Entry &e : benchmarks())
    if (names.empty() || std::find(names.begin(), names.end(), e.name) != names.end())
      figures[e.name] = e.run();
  for (const std::string &n : names)
    if (!figures.contains(n))
      {
        print("fem_benchmarks: unknown benchmark '%s' (see --list)\n", n.c_str());
        return 2;
      }
  if (!json_file.empty() && root())
    std::ofstream(json_file) << figures.dump(2) << "\n";
  return 0;
}
