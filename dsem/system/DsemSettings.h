// How the DSEM solves a scene's model: lattice resolution and convention, stiffness model,
// boundary rule, damping and solver controls (scene subsection DSEM).
#pragma once

#include "dsem/bonds/BoundaryRule.h"
#include "dsem/calibration/StiffnessModel.h"
#include "dsem/lattice/GeometryConvention.h"

#include <cstddef>

namespace dsem
{
  enum class Damping
  {
    none,
    rayleigh, // C = alpha M + beta K (dynamic problems)
    cundall,  // local non-viscous: a <- a (1 - alpha sign(F v)) per component (static answers)
    adaptive  // adaptive dynamic relaxation, c from a local stiffness estimate (static answers)
  };

  enum class StaticMethod
  {
    newton,            // Newton on the assembled sparse tangent
    dynamic_relaxation // explicit steps with Cundall or adaptive damping until the residual is small
  };

  // Which stress a j2 sphere's return maps to the yield surface (SpherePlasticity).
  enum class J2Stress
  {
    fitted_strain, // C : (E - e_p), E the Green-Lagrange strain of the least-squares fit
    lattice        // -(1/V) dW/de_p, what the lattice's bonds and cells carry at the sphere
  };

  struct DsemSettings
  {
    GeometryConvention convention = GeometryConvention::centres;
    double sphere_radius = 0.05;
    unsigned int layers = 0; // > 0: the radius follows from this many layers through the z thickness
    StiffnessModel stiffness_model = StiffnessModel::objective;
    double closure_eta = 1.0;
    BoundaryRule boundary_rule = BoundaryRule::cell;
    // j2: spheres on free faces return with zero normal stress there (SpherePlasticity::set_free_faces).
    // Off by default: it removes a spurious bending hardening, but three layers then carry too
    // little plastic moment (docs/dsem.md, "Free faces").
    bool free_face_plane_stress = false;
    // j2: the stress that yields. fitted_strain (the default) reproduces the continuum J2 model
    // exactly under homogeneous strain; lattice bounds what the springs carry, so that every
    // flow releases lattice energy (docs/dsem.md, "Return on the lattice's stress").
    J2Stress j2_stress = J2Stress::fitted_strain;
    // lattice: the return is repeated until no sphere's von Mises stress exceeds its flow stress
    // by more than this (relative), at most max_passes force evaluations.
    double j2_lattice_tolerance = 1e-3;
    unsigned int j2_lattice_max_passes = 20;

    Damping damping = Damping::none;
    double rayleigh_alpha = 0.0, rayleigh_beta = 0.0;
    double cundall_alpha = 0.5;
    bool allow_unstable_time_step = false; // expert: run a fixed step above the bound anyway
    bool allow_unstable_model = false;     // expert: run classic springs at nu > 1/4 anyway
    double energy_growth_limit = 10.0;     // instability: positive energy > limit x energy put in

    // Fracture: a bond breaks (irreversibly) when its stretch exceeds critical_stretch or, with j2,
    // when the mean equivalent plastic strain of its spheres exceeds critical_plastic_strain
    // (0 switches a criterion off).
    double critical_stretch = 0.0;
    double critical_plastic_strain = 0.0;
    bool fracture() const { return critical_stretch > 0 || critical_plastic_strain > 0; }

    // Contact between unbonded spheres: penalty stiffness = factor x interior edge kn; the stable
    // time step assumes at most max_contacts contacts per sphere.
    bool contact = false;
    double contact_stiffness_factor = 1.0;
    unsigned int max_contacts = 6;
    double contact_skin = 0.3; // contact neighbour list reach beyond 2r, in L (cost only)
    // Unbonded spheres with a common bonded neighbour do not touch (PenaltyContact).
    bool contact_skips_second_neighbours = true;

    StaticMethod static_method = StaticMethod::newton;
    double static_tolerance = 1e-10; // residual norm relative to the force scale
    unsigned int max_newton_iterations = 50;
    bool line_search = true;
    Damping relaxation_damping = Damping::adaptive;
    std::size_t max_relaxation_steps = 1000000;
  };
} // namespace dsem
