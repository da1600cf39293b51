// One solve of the study's centre-cracked plate (quarter model, static, linear elastic): either
// FEM only on a box mesh of the quarter (the reference; the crack is the free part of the
// symmetry plane x = length/2) or the hybrid model, a DSEM patch around the crack inside the FE.
// Both come from data/scenes/hybrid_cracked_plate.prm with every physical and numerical value
// overridden from the study's parameters, so a run can be repeated with `dsemfem run`.
// Measures the crack opening displacement (COD) at the crack centre and the opening profile
// along the crack face, scaled to the study's far-field stress (the problem is linear).
#pragma once

#include "apps/study/CrackRefinementParameters.h"

#include <memory>
#include <string>
#include <vector>

namespace dsemfem
{
  class Scene;

  class CrackedPlateSolver
  {
  public:
    struct Result
    {
      double cod = 0;              // opening at the crack centre at the study's far-field stress [m]
      double far_field_stress = 0; // reached by the grip pull of the scene [Pa]
      std::vector<double> profile_y, profile_opening; // along the crack face, tip to centre [m]
      unsigned long fem_dofs = 0;
      unsigned long spheres = 0;
      unsigned long unknowns = 0;
      double setup_s = 0, solve_s = 0; // wall seconds (dsem::Stopwatch)
      double time_s() const { return setup_s + solve_s; }
    };

    // Scene overrides of the FEM reference on square cells of `cell_size`.
    static std::vector<std::string> fem_overrides(const CrackRefinementParameters &p, double cell_size,
                                                  unsigned int degree);
    // Scene overrides of the hybrid model at a layer count and boundary rule.
    static std::vector<std::string> hybrid_overrides(const CrackRefinementParameters &p, unsigned int layers,
                                                     const std::string &rule);
    static std::string scene_file();
    // Reads the scene with the overrides (throws dsem::InputError).
    static std::unique_ptr<Scene> read_scene(const std::vector<std::string> &overrides);

    // Builds the problem (FEM or hybrid, by the scene's modules); throws dsem::InputError.
    CrackedPlateSolver(const CrackRefinementParameters &parameters, const Scene &scene);
    ~CrackedPlateSolver();

    bool hybrid() const;
    // Solves and measures; throws dsem::RunFailure when the solve fails.
    Result solve();

  private:
    struct Fem;
    struct Hybrid;
    const CrackRefinementParameters &parameters_;
    std::unique_ptr<Fem> fem_;
    std::unique_ptr<Hybrid> hybrid_;
    Result result_;
  };
} // namespace dsemfem
