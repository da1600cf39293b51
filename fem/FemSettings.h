// How the FEM solves a scene (subsection FEM): discretisation, solvers, damping and the
// FEM-only outputs. Plain data without deal.II, filled by apps/scene/FemSection or by code.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace fem
{
  struct FemSettings
  {
    enum class LinearSolver
    {
      direct, // sparse direct (Trilinos Amesos: MUMPS), robust for modest sizes
      cg_amg  // conjugate gradients + smoothed-aggregation AMG with all six rigid-body modes
    };

    // Displacement, stress and plastic strain sampled at n_points equidistant points from start
    // to end (both included), written to line_NAME.csv at every field output.
    struct SampleLine
    {
      std::string name;
      std::array<double, 3> start{{0, 0, 0}};
      std::array<double, 3> end{{0, 0, 0}};
      unsigned int n_points = 2;
    };

    // The resultant force int sigma . e_axis dA over the whole cross-section axis = position,
    // recorded in history.csv as NAME_fx, NAME_fy, NAME_fz.
    struct Section
    {
      std::string name;
      unsigned int axis = 0;
      double position = 0;
    };

    unsigned int degree = 2;                           // FE_Q degree (1 or 2)
    // B-bar: the dilatation is projected per cell onto P_{degree-1} (mean dilatation for Q1), so
    // nearly incompressible plastic flow does not lock.
    bool b_bar = true;
    std::array<unsigned int, 3> subdivisions{{8, 8, 2}}; // box mesh cells per direction
    unsigned int n_global_refinements = 0;
    std::string mesh_file;       // Gmsh .msh (hexahedra); empty = the Geometry box
    double mesh_distortion = 0;  // random move of interior coarse vertices, fraction of the edge length
    unsigned int distortion_seed = 1;

    LinearSolver linear_solver = LinearSolver::direct;
    double linear_tolerance = 1e-10; // cg-amg: relative residual reduction

    double newton_tolerance = 1e-8;  // ||residual|| <= tol * force scale
    unsigned int max_newton_iterations = 25;
    bool line_search = true;
    unsigned int max_cutbacks = 8;   // halvings of a load step before the run fails (smallest: step / 2^N)

    double rayleigh_alpha = 0; // C = alpha M + beta K (explicit dynamics)
    double rayleigh_beta = 0;

    // Linear buckling analysis (fem/LinearBuckling) instead of the incremental static run:
    // prestress from a linear elastic solve with the loads and prescribed displacements at
    // reference_time (the reference load), then the lowest positive factors lambda of
    // K phi = lambda (-K_sigma) phi. Buckling load = lambda x reference load.
    struct Buckling
    {
      bool enabled = false;
      unsigned int n_modes = 4;        // positive buckling factors wanted (lowest first)
      double reference_time = 1.0;     // pseudo-time of the reference load
      double tolerance = 1e-10;        // ARPACK relative accuracy of the eigenvalues 1/lambda, (0, 0.01)
      unsigned int max_iterations = 1000; // ARPACK restart iterations
      // After the linear analysis: the onset along the geometrically nonlinear path
      // (fem::FiniteStrainOnset), marched from onset_start x the first critical time in steps of
      // onset_step x it, then bisected.
      bool finite_strain_onset = false;
      double onset_start = 0.9;
      double onset_step = 0.05;
      unsigned int onset_bisections = 8;
    };

    std::vector<SampleLine> sample_lines;
    std::vector<Section> sections;
    Buckling buckling;
  };
} // namespace fem
