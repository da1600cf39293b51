#include "apps/study/CrackRefinementParameters.h"

#include "apps/scene/SceneReader.h"
#include "apps/scene/SceneSchema.h"
#include "dsem/base/InputError.h"
#include "dsem/base/NumberText.h"
#include "dsem/model/SceneText.h"

#include <deal.II/base/parameter_handler.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace dsemfem
{
  using dsem::InputError;
  using dsem::ParameterRange;

  namespace
  {
    const char *rule_names = "uniform|cell|seed|calibrated";

    std::string text(double v) { return dsem::number_text(v, 10); }

    void declare(SceneSchema &s)
    {
      s.enter_subsection("Plate");
      s.declare_real("length", 0.2, ParameterRange::positive(),
                     "Grip-to-grip length of the whole plate along the load x [m] (the quarter model is half of it).");
      s.declare_real("width", 0.1, ParameterRange::positive(), "Width of the whole plate across the load, y [m].");
      s.declare_real("thickness", 0.001, ParameterRange::positive(),
                     "Plate thickness [m]; the lattice spacing is thickness / (layers - 1).");
      s.declare_real("crack length", 0.02, ParameterRange::positive(),
                     "Length c of the central through crack, perpendicular to the load [m]; below the width.");
      s.declare_real("Young modulus", 70e9, ParameterRange::positive(), "Young's modulus E [Pa].");
      s.declare_real("Poisson ratio", 0.33, ParameterRange::open(-1.0, 0.5), "Poisson's ratio nu.");
      s.declare_real("density", 2700, ParameterRange::positive(),
                     "Mass density [kg/m^3]; the static study does not depend on it (lattice masses only).");
      s.declare_real("far-field stress", 100e6, ParameterRange::positive(),
                     "Far-field stress (grip reaction over the section) at which the crack opening is reported [Pa];\n"
                     "the problem is linear, so the opening scales with it.");
      s.leave_subsection();

      s.enter_subsection("Hybrid");
      s.declare_text("layers", "3, 5, 9", "comma-separated increasing layer counts >= 2",
                     "DSEM patch resolutions as sphere layers through the thickness: L = thickness / (layers - 1);\n"
                     "3, 5, 9 halve L twice. The FE cell size must be a whole multiple of every L.");
      s.declare_selection("boundary rule", "calibrated", rule_names,
                          "Boundary rule of the lattice (DSEM/boundary rule) of the main series.");
      s.declare_text("compared rules", "cell, uniform", "empty or a comma-separated list of uniform, cell, seed, calibrated",
                     "Further boundary rules run at the same resolutions and shown side by side (the cell rule: exact\n"
                     "energy per basic cube; the uniform rule: interior stiffness on every bond, the seed's baseline).");
      s.declare_real("FE cell size", 0.002, ParameterRange::positive(),
                     "Edge of the (square) FE cells of the hybrid model in the plane [m]; one cell through the\n"
                     "thickness. The quarter's sides, the crack tip and the patch must lie on cell faces.");
      s.declare_integer("FE degree", 2, 1, 3, "Polynomial degree of the hybrid's FE (Q1 is ghost-force free; Q2 default).");
      s.declare_real("patch depth", 0.006, ParameterRange::positive(),
                     "Extent of the DSEM region from the crack plane into the plate (x) [m], band included.");
      s.declare_real("patch margin", 0.006, ParameterRange::positive(),
                     "Extent of the DSEM region beyond the crack tip (y) [m], band included; the region runs from\n"
                     "there to the crack centre.");
      s.declare_integer("overlap cells", 1, 1, 100, "Width of the overlap band in FE cells (Coupling/overlap width).");
      s.declare_selection("weight profile", "linear", "linear|smooth", "Blending profile w_D across the band.");
      s.declare_real("weight floor", 0.05, ParameterRange::half_open(0.0, 0.5), "Band weights kept in [floor, 1 - floor].");
      s.leave_subsection();

      s.enter_subsection("Reference");
      s.declare_real("cell size", 0.005, ParameterRange::positive(),
                     "Cell size of the coarsest FEM reference mesh of the quarter [m]; the quarter's sides and the\n"
                     "crack tip must lie on cell faces.");
      s.declare_integer("refinements", 3, 1, 4,
                        "Reference meshes: the coarsest and this many halvings of the cell size; the reference value\n"
                        "is the Richardson extrapolation of the finest meshes with their observed order.");
      s.declare_integer("FE degree", 2, 1, 3, "Polynomial degree of the reference FE.");
      s.leave_subsection();

      s.enter_subsection("Output");
      s.declare_integer("profile points", 41, 2, 10000, "Points of the opening profile along the crack face.");
      s.declare_bool("plots", true, "Write the PNG plots and report.md (scripts/plot_crack_refinement.py).");
      s.leave_subsection();
    }

    // n with x = n h (to 1e-9 h), or throws naming the parameter.
    long whole_cells(double x, double h, const std::string &parameter, double value, const std::string &what)
    {
      const double n = std::round(x / h);
      if (n < 1 || std::abs(x - n * h) > 1e-9 * h)
        throw InputError(parameter, text(value), what);
      return static_cast<long>(n);
    }

    std::vector<std::string> split_list(const std::string &list)
    {
      std::vector<std::string> items;
      std::stringstream s(list);
      for (std::string item; std::getline(s, item, ',');)
        {
          item = dsem::SceneText::trim(item);
          if (!item.empty())
            items.push_back(item);
        }
      return items;
    }

    void read_into(dealii::ParameterHandler &prm, SceneSchema &schema, const std::vector<std::string> &overrides)
    {
      declare(schema);
      SceneReader reader(prm, schema, "dsemfem study crack-refinement --print-parameters");
      for (const std::string &o : overrides)
        reader.apply_override(o);
      schema.check_ranges(prm);
    }
  } // namespace

  std::vector<std::string> CrackRefinementParameters::rules() const
  {
    std::vector<std::string> r{boundary_rule};
    for (const auto &c : compared_rules)
      if (std::find(r.begin(), r.end(), c) == r.end())
        r.push_back(c);
    return r;
  }

  void CrackRefinementParameters::print(std::ostream &out, const std::vector<std::string> &overrides)
  {
    dealii::ParameterHandler prm;
    SceneSchema schema(prm);
    read_into(prm, schema, overrides);
    schema.print_prm(out, prm);
  }

  CrackRefinementParameters CrackRefinementParameters::read(const std::vector<std::string> &overrides)
  {
    dealii::ParameterHandler prm;
    SceneSchema schema(prm);
    read_into(prm, schema, overrides);
    CrackRefinementParameters p;
    p.length = prm.get_double({"Plate"}, "length");
    p.width = prm.get_double({"Plate"}, "width");
    p.thickness = prm.get_double({"Plate"}, "thickness");
    p.crack_length = prm.get_double({"Plate"}, "crack length");
    p.young_modulus = prm.get_double({"Plate"}, "Young modulus");
    p.poisson_ratio = prm.get_double({"Plate"}, "Poisson ratio");
    p.density = prm.get_double({"Plate"}, "density");
    p.far_field_stress = prm.get_double({"Plate"}, "far-field stress");

    const std::string layers_text = prm.get({"Hybrid"}, "layers");
    p.layers.clear();
    const std::string layers_allowed = "comma-separated increasing layer counts in [2, 65]";
    for (const std::string &item : split_list(layers_text))
      {
        std::istringstream s(item);
        int n = 0;
        if (!(s >> n) || !(s >> std::ws).eof() || n < 2 || n > 65 ||
            (!p.layers.empty() && n <= static_cast<int>(p.layers.back())))
          throw InputError("Hybrid/layers", layers_text, layers_allowed);
        p.layers.push_back(static_cast<unsigned int>(n));
      }
    if (p.layers.empty())
      throw InputError("Hybrid/layers", layers_text, layers_allowed);
    p.boundary_rule = prm.get({"Hybrid"}, "boundary rule");
    const std::string compared = prm.get({"Hybrid"}, "compared rules");
    p.compared_rules.clear();
    for (const std::string &r : split_list(compared))
      {
        if (r != "uniform" && r != "cell" && r != "seed" && r != "calibrated")
          throw InputError("Hybrid/compared rules", compared,
                           "empty or a comma-separated list of uniform, cell, seed, calibrated");
        p.compared_rules.push_back(r);
      }
    p.fe_cell_size = prm.get_double({"Hybrid"}, "FE cell size");
    p.fe_degree = static_cast<unsigned int>(prm.get_integer({"Hybrid"}, "FE degree"));
    p.patch_depth = prm.get_double({"Hybrid"}, "patch depth");
    p.patch_margin = prm.get_double({"Hybrid"}, "patch margin");
    p.overlap_cells = static_cast<unsigned int>(prm.get_integer({"Hybrid"}, "overlap cells"));
    p.weight_profile = prm.get({"Hybrid"}, "weight profile");
    p.weight_floor = prm.get_double({"Hybrid"}, "weight floor");
    p.reference_cell_size = prm.get_double({"Reference"}, "cell size");
    p.reference_refinements = static_cast<unsigned int>(prm.get_integer({"Reference"}, "refinements"));
    p.reference_degree = static_cast<unsigned int>(prm.get_integer({"Reference"}, "FE degree"));
    p.profile_points = static_cast<unsigned int>(prm.get_integer({"Output"}, "profile points"));
    p.plots = prm.get_bool({"Output"}, "plots");

    // ---- consistency: the geometry must fit the meshes and the lattices -------------------------
    const double half_length = 0.5 * p.length, half_width = 0.5 * p.width, half_crack = 0.5 * p.crack_length;
    if (!(p.crack_length < p.width))
      throw InputError("Plate/crack length", text(p.crack_length), "(0, width = " + text(p.width) + ")");
    const double tip = half_width - half_crack; // y of the crack tip in the quarter
    const double h = p.fe_cell_size;
    const std::string on_cells = "a whole multiple of Hybrid/FE cell size = " + text(h);
    whole_cells(half_length, h, "Hybrid/FE cell size", h, "a cell size dividing length / 2 = " + text(half_length));
    whole_cells(half_width, h, "Hybrid/FE cell size", h, "a cell size dividing width / 2 = " + text(half_width));
    whole_cells(half_crack, h, "Hybrid/FE cell size", h,
                "a cell size dividing crack length / 2 = " + text(half_crack) + " (the crack tip on a cell face)");
    const long depth_cells = whole_cells(p.patch_depth, h, "Hybrid/patch depth", p.patch_depth, on_cells);
    const long margin_cells = whole_cells(p.patch_margin, h, "Hybrid/patch margin", p.patch_margin, on_cells);
    if (p.patch_depth > half_length + 1e-9 * h)
      throw InputError("Hybrid/patch depth", text(p.patch_depth), "at most length / 2 = " + text(half_length));
    if (p.patch_margin > tip + 1e-9 * h)
      throw InputError("Hybrid/patch margin", text(p.patch_margin),
                       "at most the ligament width / 2 - c / 2 = " + text(tip));
    // A band runs along the patch faces inside the body; at least one core cell must remain.
    const bool depth_banded = p.patch_depth < half_length - 1e-9 * h;
    const bool margin_banded = p.patch_margin < tip - 1e-9 * h;
    if (!depth_banded && !margin_banded)
      throw InputError("Hybrid/patch depth", text(p.patch_depth), "a patch smaller than the quarter (FEM elsewhere)");
    if ((depth_banded && depth_cells < static_cast<long>(p.overlap_cells) + 1) ||
        (margin_banded && margin_cells < static_cast<long>(p.overlap_cells) + 1))
      throw InputError("Hybrid/overlap cells", std::to_string(p.overlap_cells),
                       "at most patch depth and patch margin in cells minus one (a core of one cell), here " +
                         std::to_string(std::min(depth_banded ? depth_cells : margin_cells,
                                                 margin_banded ? margin_cells : depth_cells) -
                                        1));
    for (const unsigned int n : p.layers)
      {
        const double L = p.spacing(n);
        const double k = std::round(h / L);
        if (k < 1 || std::abs(h - k * L) > 1e-9 * L)
          throw InputError("Hybrid/layers", layers_text,
                           "layer counts whose spacing thickness / (layers - 1) divides Hybrid/FE cell size = " +
                             text(h) + " (here " + std::to_string(n) + " layers: L = " + text(L) + ")");
      }
    const double r = p.reference_cell_size;
    const std::string ref_allowed = "a cell size dividing length / 2, width / 2 and crack length / 2 (" +
                                    text(half_length) + ", " + text(half_width) + ", " + text(half_crack) + ")";
    whole_cells(half_length, r, "Reference/cell size", r, ref_allowed);
    whole_cells(half_width, r, "Reference/cell size", r, ref_allowed);
    whole_cells(half_crack, r, "Reference/cell size", r, ref_allowed);
    // The finest reference mesh must stay within reach of the direct solver on a workstation:
    // 20 000 Q2 cells of the one-cell-thick quarter are about 0.7 M DoFs (the default's finest,
    // 12 800 cells, takes 45 s and 2 GB on one core).
    const double max_cells = 2e4;
    const double finest = r / double(1u << p.reference_refinements);
    const double n_cells = (half_length / finest) * (half_width / finest);
    if (n_cells > max_cells)
      throw InputError("Reference/refinements", std::to_string(p.reference_refinements),
                       "fewer with Reference/cell size = " + text(r) + " (the finest mesh would have " +
                         text(n_cells) + " cells; at most 20000)");
    return p;
  }
} // namespace dsemfem
