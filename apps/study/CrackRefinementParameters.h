// The parameters of `dsemfem study crack-refinement`: every physical and numerical setting of the
// study, declared once (deal.II ParameterHandler through SceneSchema, so --print-parameters lists
// them with default, allowed values and meaning), read from --set overrides and checked before
// anything is written: a bad value is a dsem::InputError naming the parameter, its value and the
// allowed range (exit 2).
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace dsemfem
{
  class CrackRefinementParameters
  {
  public:
    // Plate (whole plate; the study solves the quarter x < length/2, y < width/2).
    double length = 0.2;         // grip to grip, along the load x [m]
    double width = 0.1;          // across the load, y [m]
    double thickness = 0.001;    // [m]
    double crack_length = 0.02;  // c, the whole crack [m]
    double young_modulus = 70e9; // [Pa]
    double poisson_ratio = 0.33;
    double density = 2700;       // only for the lattice's masses; a static study does not use it
    double far_field_stress = 100e6; // the COD is reported at this far-field stress [Pa]

    // Hybrid model.
    std::vector<unsigned int> layers{3, 5, 9}; // lattice resolutions: L = thickness / (layers - 1)
    std::string boundary_rule = "calibrated";
    std::vector<std::string> compared_rules{"cell", "uniform"}; // more rules at the same resolutions
    double fe_cell_size = 0.002;
    unsigned int fe_degree = 2;
    double patch_depth = 0.006;   // DSEM region from the crack plane into the plate (x) [m]
    double patch_margin = 0.006;  // DSEM region beyond the crack tip (y) [m]
    unsigned int overlap_cells = 1;
    std::string weight_profile = "linear";
    double weight_floor = 0.05;

    // FEM reference: the same quarter with the crack as the free part of the symmetry plane.
    double reference_cell_size = 0.005; // coarsest reference mesh [m]
    unsigned int reference_refinements = 3; // meshes h, h/2, ..., h/2^refinements
    unsigned int reference_degree = 2;

    // Output.
    unsigned int profile_points = 41; // opening profile along the crack face
    bool plots = true;

    // Reads the overrides ("Subsection/name = value") on top of the defaults and checks every
    // value and their consistency. Throws dsem::InputError.
    static CrackRefinementParameters read(const std::vector<std::string> &overrides);
    // The annotated listing (a valid parameter file) of the values after the overrides.
    static void print(std::ostream &out, const std::vector<std::string> &overrides);

    // Lattice spacing at a layer count.
    double spacing(unsigned int n_layers) const { return thickness / (n_layers - 1); }
    // Every rule of the study, the main one first.
    std::vector<std::string> rules() const;
  };
} // namespace dsemfem
