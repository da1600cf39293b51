#include "apps/scene/FemSection.h"

#include "dsem/base/InputError.h"
#include "dsem/model/SceneText.h"

#include <filesystem>
#include <limits>
#include <set>
#include <stdexcept>

namespace dsemfem
{
  using dsem::InputError;
  using dsem::ParameterRange;
  using dsem::SceneText;

  void FemSection::declare(SceneSchema &s)
  {
    s.enter_subsection("FEM");
    s.declare_integer("degree", 2, 1, 2,
                      "Polynomial degree of the displacement element: 1 = trilinear (Q1), 2 = triquadratic\n"
                      "(Q2, 27 nodes; use it for plates, with at least 2 cells through the thickness).");
    s.declare_text("subdivisions", "8, 8, 2", "three positive integers 'nx, ny, nz'",
                   "Cells of the box mesh along x, y and z before global refinement (the Geometry box).\n"
                   "Ignored with a mesh file.");
    s.declare_integer("global refinements", 0, 0, 6, "Times every cell is split into 8 after the mesh is made.");
    s.declare_text("mesh file", "", "empty, or the path of a Gmsh .msh file of hexahedra",
                   "Gmsh mesh (ASCII .msh, hexahedra only) instead of the box; a relative path is taken\n"
                   "from the scene file's directory. Its bounding box must be the Geometry box, whose\n"
                   "faces x-, ..., z+ the regions name.");
    s.declare_real("mesh distortion", 0.0, ParameterRange::half_open(0.0, 0.4),
                   "Moves every interior vertex of the coarse mesh randomly by this fraction of its\n"
                   "shortest edge (reproducible; for robustness and patch tests). 0 = none.");
    s.declare_integer("distortion seed", 1, 0, 1000000000, "Random seed of the mesh distortion.");
    s.declare_bool("B-bar", true,
                   "Project the dilatation cell-wise onto polynomials one degree lower (mean dilatation\n"
                   "for Q1), which removes volumetric locking in plastic flow; false = plain full\n"
                   "integration.");
    s.declare_selection("linear solver", "direct", "direct|cg-amg",
                        "direct: sparse direct solver (MUMPS through Trilinos Amesos), robust for modest\n"
                        "sizes; cg-amg: conjugate gradients with smoothed-aggregation AMG (Trilinos ML) using\n"
                        "all six rigid-body modes, for large meshes.");
    s.declare_real("linear tolerance", 1e-10, ParameterRange::open(0.0, 1.0),
                   "cg-amg: relative residual reduction of each linear solve.");
    s.declare_real("Newton tolerance", 1e-8, ParameterRange::open(0.0, 1.0),
                   "Static convergence: ||f_int - f_ext|| on free DoFs <= tolerance x max(||f_ext||, ||f_int||).");
    s.declare_integer("max Newton iterations", 25, 1, 1000, "Newton iterations per load (sub)step before a cut-back.");
    s.declare_bool("line search", true, "Backtracking line search on the residual norm in Newton.");
    s.declare_integer("max cut-backs", 8, 0, 30,
                      "Halvings of a load step that fails to converge before the run stops (exit 3): the\n"
                      "smallest increment is the load step / 2^N. An easy substep doubles it back.");
    s.declare_real("Rayleigh alpha", 0.0, ParameterRange::non_negative(),
                   "Dynamic analysis: mass-proportional damping alpha [1/s] (C = alpha M + beta K).");
    s.declare_real("Rayleigh beta", 0.0, ParameterRange::non_negative(),
                   "Dynamic analysis: stiffness-proportional damping beta [s]; reduces the stable step.");
    s.declare_text("sample lines", "", "a ';'-separated list of 'NAME : x0, y0, z0 -> x1, y1, z1 : N'",
                   "Lines along which displacement, stress, von Mises stress and equivalent plastic\n"
                   "strain are sampled at N equidistant points (ends included) at every field output,\n"
                   "into line_NAME.csv. Example: I : 0, 0.06, 0.006 -> 0.12, 0.06, 0.006 : 121");
    s.declare_text("sections", "", "a ';'-separated list of 'NAME : AXIS = VALUE' with AXIS one of x, y, z",
                   "Cross-sections whose resultant force int sigma . n dA (n = +AXIS, the force of the\n"
                   "positive side on the negative side) is recorded in history.csv: NAME_fx, NAME_fy,\n"
                   "NAME_fz by quadrature of the recovered stress on the cut, and NAME_nodal_fx, ... from\n"
                   "nodal forces (exact discrete equilibrium; planes on cell faces, else NaN).\n"
                   "Example: quarter : x = 0.03");
    s.leave_subsection();

    // Read by the FEM runner only (SceneRunner refuses it for other modules).
    s.enter_subsection("Buckling");
    s.declare_bool("enabled", false,
                   "true: a linear buckling analysis of the FEM model instead of the incremental static\n"
                   "run (modules = fem, Analysis/type = static, Material/plasticity = none). Prestress =\n"
                   "the linear elastic solution under the loads and prescribed displacements at the\n"
                   "reference time (the reference load); then the lowest positive factors lambda of\n"
                   "K phi = lambda (-K_sigma) phi (ARPACK, K factorised by MUMPS). Buckling load = lambda x\n"
                   "reference load. Writes buckling.csv, modes.xdmf (Output/write fields) and the\n"
                   "prestress state (history.csv, fields.xdmf).");
    s.declare_integer("number of modes", 4, 1, 50, "Lowest positive buckling factors and modes wanted.");
    s.declare_real("reference time", 1.0, ParameterRange::positive(),
                   "Pseudo-time [s] at which the load and displacement functions give the reference load.");
    s.declare_real("eigen tolerance", 1e-10, ParameterRange::open(0.0, 1e-2),
                   "ARPACK relative accuracy of the eigenvalues theta = 1/lambda.");
    s.declare_integer("max iterations", 1000, 1, 100000, "ARPACK restart iterations before the run fails (exit 3).");
    s.declare_bool("finite strain onset", false,
                   "true: after the linear analysis, the onset along the geometrically nonlinear path\n"
                   "(total-Lagrangian Saint Venant-Kirchhoff, full Gauss integration, Newton at increasing\n"
                   "pseudo-time, onset = first loss of positive definiteness of the tangent: its\n"
                   "Cholesky fails): marched from 'onset start' x the first critical time in steps of\n"
                   "'onset step' x it, then bisected.\n"
                   "The like-for-like reference of a DSEM onset. Serial, prescribed displacements only (no\n"
                   "Loads); its element has no B-bar (set FEM/B-bar = false to compare with the linear).");
    s.declare_real("onset start", 0.9, ParameterRange::open(0.0, 10.0),
                   "First point of the finite-strain onset's march, over the linear critical time (below\n"
                   "the onset: lower it when the run fails with 'indefinite already').");
    s.declare_real("onset step", 0.05, ParameterRange::open(0.0, 1.0),
                   "Step of the march (at most 40 steps), over the linear critical time.");
    s.declare_integer("onset bisections", 8, 1, 30, "Bisections of the finite-strain onset's bracket.");
    s.leave_subsection();
  }

  namespace
  {
    const std::string line_form = "'NAME : x0, y0, z0 -> x1, y1, z1 : N' (N >= 2)";

    unsigned int to_count(const std::string &text, unsigned int min, unsigned int max)
    {
      const std::string t = SceneText::trim(text);
      std::size_t used = 0;
      long value = 0;
      try
        {
          value = std::stol(t, &used);
        }
      catch (const std::exception &)
        {
          throw std::invalid_argument("not an integer");
        }
      if (used != t.size() || value < static_cast<long>(min) || value > static_cast<long>(max))
        throw std::invalid_argument("out of range");
      return static_cast<unsigned int>(value);
    }

    std::array<double, 3> to_point(const std::string &text)
    {
      const std::vector<std::string> parts = SceneText::split_top_level(text, ',');
      if (parts.size() != 3)
        throw std::invalid_argument("a point needs three coordinates");
      return {{SceneText::to_double(parts[0]), SceneText::to_double(parts[1]), SceneText::to_double(parts[2])}};
    }

    void check_name(const std::string &name, std::set<std::string> &used, const std::string &parameter,
                    const std::string &entry)
    {
      if (name.empty() || name.find_first_of(",\" /\\:;") != std::string::npos)
        throw InputError(parameter, entry, "a NAME without spaces, commas, quotes, slashes, ':' or ';'");
      if (!used.insert(name).second)
        throw InputError(parameter, entry, "distinct names (" + name + " appears twice)");
    }
  } // namespace

  fem::FemSettings FemSection::parse(const dealii::ParameterHandler &prm, const std::string &scene_file)
  {
    const std::vector<std::string> path{"FEM"};
    fem::FemSettings s;
    s.degree = prm.get_integer(path, "degree");

    const std::string subdivisions = prm.get(path, "subdivisions");
    try
      {
        const std::vector<std::string> parts = SceneText::split_top_level(subdivisions, ',');
        if (parts.size() != 3)
          throw std::invalid_argument("three values");
        for (unsigned int d = 0; d < 3; ++d)
          s.subdivisions[d] = to_count(parts[d], 1, 100000);
      }
    catch (const std::invalid_argument &)
      {
        throw InputError("FEM/subdivisions", subdivisions, "three integers in [1, 100000], e.g. 24, 24, 2");
      }
    s.n_global_refinements = prm.get_integer(path, "global refinements");

    const std::string mesh = SceneText::trim(prm.get(path, "mesh file"));
    if (!mesh.empty())
      {
        std::filesystem::path file(mesh);
        if (file.is_relative() && !scene_file.empty())
          file = std::filesystem::path(scene_file).parent_path() / file;
        if (!std::filesystem::is_regular_file(file))
          throw InputError("FEM/mesh file", mesh, "an existing Gmsh .msh file (relative paths start at the scene's directory)");
        s.mesh_file = file.string();
      }
    s.mesh_distortion = prm.get_double(path, "mesh distortion");
    s.distortion_seed = prm.get_integer(path, "distortion seed");
    s.b_bar = prm.get_bool(path, "B-bar");
    s.linear_solver =
      prm.get(path, "linear solver") == "cg-amg" ? fem::FemSettings::LinearSolver::cg_amg : fem::FemSettings::LinearSolver::direct;
    s.linear_tolerance = prm.get_double(path, "linear tolerance");
    s.newton_tolerance = prm.get_double(path, "Newton tolerance");
    s.max_newton_iterations = prm.get_integer(path, "max Newton iterations");
    s.line_search = prm.get_bool(path, "line search");
    s.max_cutbacks = prm.get_integer(path, "max cut-backs");
    s.rayleigh_alpha = prm.get_double(path, "Rayleigh alpha");
    s.rayleigh_beta = prm.get_double(path, "Rayleigh beta");

    std::set<std::string> names;
    const std::string lines_parameter = "FEM/sample lines";
    std::vector<std::string> entries;
    try
      {
        entries = SceneText::split_top_level(prm.get(path, "sample lines"), ';', true);
      }
    catch (const std::invalid_argument &e)
      {
        throw InputError(lines_parameter, prm.get(path, "sample lines"), line_form + " (" + e.what() + ")");
      }
    for (const std::string &entry : entries)
      {
        const std::vector<std::string> parts = SceneText::split_top_level(entry, ':');
        if (parts.size() != 3)
          throw InputError(lines_parameter, entry, line_form);
        fem::FemSettings::SampleLine line;
        line.name = parts[0];
        check_name(line.name, names, lines_parameter, entry);
        const std::size_t arrow = parts[1].find("->");
        if (arrow == std::string::npos)
          throw InputError(lines_parameter, entry, line_form);
        try
          {
            line.start = to_point(parts[1].substr(0, arrow));
            line.end = to_point(parts[1].substr(arrow + 2));
            line.n_points = to_count(parts[2], 2, 1000000);
          }
        catch (const std::invalid_argument &)
          {
            throw InputError(lines_parameter, entry, line_form);
          }
        s.sample_lines.push_back(line);
      }

    const std::string sections_parameter = "FEM/sections";
    const std::string section_form = "'NAME : AXIS = VALUE' with AXIS one of x, y, z";
    names.clear();
    try
      {
        entries = SceneText::split_top_level(prm.get(path, "sections"), ';', true);
      }
    catch (const std::invalid_argument &e)
      {
        throw InputError(sections_parameter, prm.get(path, "sections"), section_form + " (" + e.what() + ")");
      }
    for (const std::string &entry : entries)
      {
        const std::vector<std::string> parts = SceneText::split_top_level(entry, ':');
        if (parts.size() != 2)
          throw InputError(sections_parameter, entry, section_form);
        fem::FemSettings::Section section;
        section.name = parts[0];
        check_name(section.name, names, sections_parameter, entry);
        const std::size_t eq = parts[1].find('=');
        if (eq == std::string::npos)
          throw InputError(sections_parameter, entry, section_form);
        const std::string axis = SceneText::trim(parts[1].substr(0, eq));
        if (axis != "x" && axis != "y" && axis != "z")
          throw InputError(sections_parameter, entry, section_form);
        section.axis = axis[0] - 'x';
        try
          {
            section.position = SceneText::to_double(parts[1].substr(eq + 1));
          }
        catch (const std::invalid_argument &)
          {
            throw InputError(sections_parameter, entry, section_form);
          }
        s.sections.push_back(section);
      }

    const std::vector<std::string> buckling{"Buckling"};
    s.buckling.enabled = prm.get_bool(buckling, "enabled");
    s.buckling.n_modes = prm.get_integer(buckling, "number of modes");
    s.buckling.reference_time = prm.get_double(buckling, "reference time");
    s.buckling.tolerance = prm.get_double(buckling, "eigen tolerance");
    s.buckling.max_iterations = prm.get_integer(buckling, "max iterations");
    s.buckling.finite_strain_onset = prm.get_bool(buckling, "finite strain onset");
    s.buckling.onset_start = prm.get_double(buckling, "onset start");
    s.buckling.onset_step = prm.get_double(buckling, "onset step");
    s.buckling.onset_bisections = prm.get_integer(buckling, "onset bisections");
    return s;
  }
} // namespace dsemfem
