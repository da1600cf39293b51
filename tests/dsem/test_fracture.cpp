// Cracks, breaking bonds and contact: the crack-opening displacement of a centre-cracked plate
// against LEFM under refinement, a notched bar that fails at its notch (and whose broken bonds
// stay broken), blocks pushed together and an elastic impact with penalty contact.
#include "DsemTestSupport.h"
#include "dsem/contact/PenaltyContact.h"
#include "dsem/integrators/ExplicitIntegrator.h"
#include "dsem/model/CentreCrackLefm.h"
#include "dsem/solvers/StaticNewtonSolver.h"
#include "dsem/system/DsemSystem.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

using namespace dsem;

namespace
{
  Constraint fixed(const std::string &region, std::array<bool, 3> components)
  {
    Constraint c;
    c.region = Region::parse(region);
    c.components = components;
    return c;
  }

  std::string format(const char *pattern, double a, double b = 0, double c = 0, double d = 0)
  {
    char text[256];
    std::snprintf(text, sizeof text, pattern, a, b, c, d);
    return text;
  }

  // Centre crack 2a in a plate 2b x H (H = 2 W), plane stress, uniform tension sigma on y+-.
  // Returns the opening at the crack centre over the LEFM value with Tada's finite-width factor
  // (dsem/model/CentreCrackLefm.h).
  double cod_ratio(int a_cells)
  {
    const double L = 1e-3, E = 70e9, sigma = 10e6, ratio = 0.25;
    const int b_cells = static_cast<int>(a_cells / ratio + 0.5), nx = 2 * b_cells, ny = 2 * nx + 1;
    Model m;
    m.material.young_modulus = E;
    m.material.poisson_ratio = 0.33;
    m.geometry.size = {{nx * L, ny * L, L}}; // two layers: a plate in plane stress
    const double b = b_cells * L, a = a_cells * L, y0 = 0.5 * ny * L; // y0 between two sphere layers
    m.geometry.cracks.push_back(Crack::parse(format("slit(%.17g, %.17g, %.17g, %.17g)", b - a, y0, b + a, y0)));
    for (const char *face : {"y+", "y-"})
      {
        PressureLoad p;
        p.face = Region::parse(face);
        p.value = TimeFunction::constant(-sigma); // tension
        m.loads.pressures.push_back(p);
      }
    // Symmetry line x = b, one point in y, mid-plane symmetry in z.
    m.constraints.push_back(fixed(format("box(%.17g, -1, -1, %.17g, 1, 1)", b, b), {{true, false, false}}));
    m.constraints.push_back(fixed(format("point(%.17g, 0, 0)", b), {{false, true, false}}));
    m.constraints.push_back(fixed("z-", {{false, false, true}}));
    DsemSystem system(m, dsem_test::settings(StiffnessModel::objective, BoundaryRule::cell, L));
    StaticNewtonSolver solver(system);
    VectorField u(system.n_spheres());
    solver.solve(1.0, u);
    const int j0 = ny / 2; // the sphere layer just below the crack
    double cod = 0;
    for (int k = 0; k < 2; ++k)
      cod += 0.5 * (u.y[system.lattice().index(b_cells, j0 + 1, k)] - u.y[system.lattice().index(b_cells, j0, k)]);
    return cod / CentreCrackLefm::opening(sigma, a, b, E);
  }
} // namespace

TEST(Cracks, CentreCrackOpeningConvergesToLefm)
{
  std::vector<double> ratios;
  for (int a : {4, 8, 16})
    {
      ratios.push_back(cod_ratio(a));
      std::printf("centre crack a = %2d L: COD / LEFM = %.4f\n", a, ratios.back());
    }
  EXPECT_LT(std::abs(ratios[2] - 1), 0.10);
  EXPECT_LT(std::abs(ratios[1] - 1), std::abs(ratios[0] - 1));
  EXPECT_LT(std::abs(ratios[2] - 1), std::abs(ratios[1] - 1));
  // The error is first order in L / a (the crack's effective length is a + O(L)): Richardson
  // extrapolation of the two finest lands on LEFM.
  const double extrapolated = 2 * ratios[2] - ratios[1];
  std::printf("Richardson extrapolation: %.4f\n", extrapolated);
  EXPECT_NEAR(extrapolated, 1.0, 0.02);
}

TEST(Cracks, CrackFaceSpheresAreSurfaceSpheresForTheRules)
{
  const double L = 1e-3;
  Model m = dsem_test::box_model({{9, 9, 3}}, L, 200e9, 0.3);
  // A slit between the layers y = 4 L and 5 L... placed between sphere layers at y = 4.5 L.
  m.geometry.cracks.push_back(Crack::parse("slit(0.002, 0.0045, 0.006, 0.0045)"));
  DsemSystem system(m, dsem_test::settings(StiffnessModel::objective, BoundaryRule::cell, L));
  const CubicLattice &lat = system.lattice();
  // A sphere inside the plate just below the slit lost its bonds across it: 13 neighbours like a
  // free-face sphere (interior in z: grid k = 1), and the y-edge bond of a face sphere has half
  // stiffness under the cell rule... the cells across the slit are gone.
  EXPECT_EQ(lat.n_neighbours(lat.index(4, 4, 1)), 13);
  EXPECT_EQ(lat.n_neighbours(lat.index(4, 5, 1)), 13);
  EXPECT_NEAR(system.stiffness().rule_factor(lat.index(4, 4, 1), 0), 0.5, 1e-15);
  EXPECT_FALSE(lat.has_bond(lat.index(4, 4, 1), 1));
}

TEST(Fracture, NotchedBarFailsAtTheNotchAndBrokenBondsStayBroken)
{
  const double L = 1e-3;
  Model m = dsem_test::box_model({{41, 11, 2}}, L, 200e9, 0.3);
  // Edge notch of depth 3 L at x = 20.5 L (between two sphere layers).
  m.geometry.cracks.push_back(Crack::parse("slit(0.0205, -0.001, 0.0205, 0.003)"));
  m.analysis.type = Analysis::Type::dynamic;
  const double length = 40 * L, c = std::sqrt(m.material.p_wave_modulus() / m.material.density);
  const double T = 400 * length / c, stretch = 2e-3;
  m.constraints.push_back(fixed("x-", {{true, true, true}}));
  Constraint pull;
  pull.region = Region::parse("x+");
  pull.type = Constraint::Type::displacement;
  pull.components = {{true, false, false}};
  // Pull to twice the breaking stretch over T, then push back to zero.
  pull.value[0].function = [=](double t) {
    const double peak = 2 * stretch * length;
    return t < T ? peak * t / T : peak * std::max(0.0, 2 - t / T);
  };
  m.constraints.push_back(pull);
  DsemSettings settings = dsem_test::settings(StiffnessModel::objective, BoundaryRule::cell, L);
  settings.critical_stretch = stretch;
  settings.damping = Damping::rayleigh;
  settings.rayleigh_alpha = 0.5 * c / length; // damp the lowest axial modes
  DsemSystem system(m, settings);
  ExplicitIntegrator integrator(system, 0.9 * system.time_step_bound(), settings.damping);
  integrator.initialize(0.0);
  const auto right = system.select(Region::parse("x+"), "test");
  double peak_force = 0;
  while (integrator.time() < T)
    {
      integrator.step();
      peak_force = std::max(peak_force, integrator.reaction(right)[0]);
    }
  const std::size_t broken = system.n_broken_bonds();
  ASSERT_GT(broken, 0u);
  // Every broken bond lies at the notch section.
  for (std::size_t s = 0; s < system.n_spheres(); ++s)
    for (int d = 0; d < CubicLattice::n_directions; ++d)
      {
        const auto e = CubicLattice::directions()[d];
        const auto g = system.lattice().grid_index(s);
        if (system.lattice().inside(g[0] + e[0], g[1] + e[1], g[2] + e[2]) && !system.lattice().has_bond(s, d))
          {
            const double x_mid = (g[0] + 0.5 * e[0]) * L;
            const bool notch_cut = x_mid == 20.5 * L && g[1] + 0.5 * e[1] < 3.0; // never created
            if (!notch_cut)
              EXPECT_NEAR(x_mid, 20.5 * L, 2.01 * L) << "broken bond away from the notch";
          }
      }
  // Separated: the grip carries (almost) nothing at the end of the pull.
  EXPECT_LT(std::abs(integrator.reaction(right)[0]), 0.05 * peak_force);
  std::printf("notched bar: %zu broken bonds, peak force %.4g N, force at separation %.3g N\n", broken, peak_force,
              integrator.reaction(right)[0]);
  // Pushing the halves back together heals nothing: every bond missing now is still missing.
  std::vector<std::pair<std::size_t, int>> missing;
  for (std::size_t s = 0; s < system.n_spheres(); ++s)
    for (int d = 0; d < CubicLattice::n_directions; ++d)
      {
        const auto e = CubicLattice::directions()[d];
        const auto g = system.lattice().grid_index(s);
        if (system.lattice().inside(g[0] + e[0], g[1] + e[1], g[2] + e[2]) && !system.lattice().has_bond(s, d))
          missing.emplace_back(s, d);
      }
  while (integrator.time() < 2 * T)
    integrator.step();
  for (const auto &[s, d] : missing)
    EXPECT_FALSE(system.lattice().has_bond(s, d));
  EXPECT_GE(system.n_broken_bonds(), broken);
}

namespace
{
  // Two blocks: one lattice cut in two by a crack through its whole section at x = 10.5 L.
  Model two_blocks(double L)
  {
    Model m = dsem_test::box_model({{22, 6, 6}}, L, 200e9, 0.3);
    m.geometry.cracks.push_back(Crack::parse(format("rectangle(%.17g, 0.0025, 0.0025, 1, 0, 0, 0, 1, 0, 1, 1)", 10.5 * L)));
    m.analysis.type = Analysis::Type::dynamic;
    return m;
  }
} // namespace

TEST(Contact, BlocksPushedTogetherOverlapLittle)
{
  const double L = 1e-3;
  Model m = two_blocks(L);
  const double length = 21 * L, c = std::sqrt(m.material.p_wave_modulus() / m.material.density);
  const double T = 200 * length / c, squeeze = 2e-3 * length; // nominal strain 2e-3: ~400 MPa
  m.constraints.push_back(fixed("x-", {{true, false, false}}));
  m.constraints.push_back(fixed("box(0, 0, 0, 1, 0, 1)", {{false, true, false}}));
  m.constraints.push_back(fixed("box(0, 0, 0, 1, 1, 0)", {{false, false, true}}));
  Constraint push;
  push.region = Region::parse("x+");
  push.type = Constraint::Type::displacement;
  push.components = {{true, false, false}};
  push.value[0].function = [=](double t) { return -squeeze * std::min(t / T, 1.0); };
  m.constraints.push_back(push);
  DsemSettings settings = dsem_test::settings(StiffnessModel::objective, BoundaryRule::cell, L);
  settings.contact = true;
  settings.damping = Damping::rayleigh;
  settings.rayleigh_alpha = 0.5 * c / length;
  DsemSystem system(m, settings);
  ExplicitIntegrator integrator(system, 0.9 * system.time_step_bound(), settings.damping);
  integrator.initialize(0.0);
  while (integrator.time() < 1.5 * T)
    integrator.step();
  const double r = 0.5 * L;
  const double force = -integrator.reaction(system.select(Region::parse("x+"), "test"))[0];
  std::printf("blocks pushed together: max overlap %.3e r, %zu contacts, force %.4g N (elastic estimate %.4g N)\n",
              integrator.max_contact_overlap() / r, integrator.contact().n_contacts, force,
              200e9 * 2e-3 * (5 * L) * (5 * L));
  EXPECT_GT(integrator.contact().n_contacts, 0u);
  EXPECT_LT(integrator.max_contact_overlap(), 0.05 * r);
  // The contact carries the load: the force is that of the compressed bar (within 10%).
  EXPECT_NEAR(force / (200e9 * 2e-3 * (5 * L) * (5 * L)), 1.0, 0.1);
}

TEST(Contact, ElasticImpactConservesEnergy)
{
  const double L = 1e-3;
  Model m = two_blocks(L);
  DsemSettings settings = dsem_test::settings(StiffnessModel::objective, BoundaryRule::cell, L);
  settings.contact = true;
  DsemSystem system(m, settings);
  // The right block moves left at 2 m/s into the resting left block.
  VectorField v(system.n_spheres());
  for (std::size_t s = 0; s < system.n_spheres(); ++s)
    if (system.lattice().grid_index(s)[0] >= 11)
      v.x[s] = -2.0;
  ExplicitIntegrator integrator(system, 0.9 * system.time_step_bound(), Damping::none);
  integrator.initialize(0.0, VectorField(), v);
  const double initial = integrator.energies().initial;
  double worst = 0;
  const double c = std::sqrt(m.material.p_wave_modulus() / m.material.density);
  while (integrator.time() < 8 * 21 * L / c)
    {
      integrator.step();
      worst = std::max(worst, std::abs(integrator.energies().balance()));
    }
  // Momentum went to the left block.
  double left_momentum = 0;
  const VectorField vel = integrator.velocity();
  for (std::size_t s = 0; s < system.n_spheres(); ++s)
    if (system.lattice().grid_index(s)[0] < 11)
      left_momentum += system.mass()[s] * vel.x[s];
  std::printf("elastic impact: max |energy error| = %.3e of the initial energy, max overlap %.3e r, "
              "left block momentum %.3g kg m/s\n",
              worst / initial, integrator.max_contact_overlap() / (0.5 * L), left_momentum);
  EXPECT_LT(worst, 0.02 * initial);
  EXPECT_LT(left_momentum, 0.0);
  EXPECT_LT(integrator.max_contact_overlap(), 0.05 * 0.5 * L);
}

namespace
{
  // Is there an intact bond between spheres s and t?
  bool intact_bond(const CubicLattice &lattice, std::size_t s, std::size_t t)
  {
    const auto gs = lattice.grid_index(s), gt = lattice.grid_index(t);
    bool bonded = false;
    for (int d = 0; d < CubicLattice::n_directions; ++d)
      {
        const auto &e = CubicLattice::directions()[d];
        if (gt[0] - gs[0] == e[0] && gt[1] - gs[1] == e[1] && gt[2] - gs[2] == e[2])
          bonded = lattice.has_bond(s, d);
        if (gs[0] - gt[0] == e[0] && gs[1] - gt[1] == e[1] && gs[2] - gt[2] == e[2])
          bonded = lattice.has_bond(t, d);
      }
    return bonded;
  }

  // Contact forces by testing every pair of spheres (the oracle for the neighbour list); with
  // skip_second_neighbours, a pair with a common neighbour bonded to both (searched over every
  // sphere) does not touch.
  VectorField all_pairs_contact_forces(const CubicLattice &lattice, const VectorField &u, double k,
                                       std::size_t &n_contacts, bool skip_second_neighbours = true)
  {
    const double L = lattice.spacing();
    VectorField f(lattice.n_spheres());
    n_contacts = 0;
    for (std::size_t s = 0; s < lattice.n_spheres(); ++s)
      for (std::size_t t = s + 1; t < lattice.n_spheres(); ++t)
        {
          const auto gs = lattice.grid_index(s), gt = lattice.grid_index(t);
          bool bonded = intact_bond(lattice, s, t);
          const double r[3] = {(gt[0] - gs[0]) * L + u.x[t] - u.x[s], (gt[1] - gs[1]) * L + u.y[t] - u.y[s],
                               (gt[2] - gs[2]) * L + u.z[t] - u.z[s]};
          const double d = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
          if (bonded || d >= L || d <= 0)
            continue;
          if (skip_second_neighbours)
            {
              bool common = false;
              for (std::size_t c = 0; c < lattice.n_spheres() && !common; ++c)
                common = c != s && c != t && intact_bond(lattice, s, c) && intact_bond(lattice, c, t);
              if (common)
                continue;
            }
          ++n_contacts;
          const double scale = k * (L - d) / d;
          f.x[t] += scale * r[0], f.y[t] += scale * r[1], f.z[t] += scale * r[2];
          f.x[s] -= scale * r[0], f.y[s] -= scale * r[1], f.z[s] -= scale * r[2];
        }
    return f;
  }

  double largest_difference(const VectorField &a, const VectorField &b)
  {
    double worst = 0;
    for (int c = 0; c < 3; ++c)
      for (std::size_t s = 0; s < a.size(); ++s)
        worst = std::max(worst, std::abs(a.component(c)[s] - b.component(c)[s]));
    return worst;
  }
} // namespace

// The Verlet list must find every pair the all-pairs search finds while the spheres drift, be
// reused while they move little, be rebuilt when they move more than half the skin, and see a
// bond removed since it was built.
TEST(Contact, NeighbourListFindsWhatTheAllPairsSearchFinds)
{
  const double L = 1e-3, k = 1e6;
  CubicLattice lattice({{7, 6, 5}}, L, {{0, 0, 0}}, GeometryConvention::centres);
  // A crack plane between x = 3 and 4: bonds crossing it never exist.
  lattice.create_bonds([&](std::size_t a, std::size_t b) {
    return (lattice.grid_index(a)[0] <= 3) == (lattice.grid_index(b)[0] <= 3);
  });
  const double skin = 0.3 * L;
  PenaltyContact contact(lattice, k, skin), every_time(lattice, k, 0.0); // the latter rebuilt at each call
  PenaltyContact every_pair(lattice, k, skin, false);                       // second neighbours touch too
  std::mt19937 random(7);
  std::uniform_real_distribution<double> jitter(-0.25 * L, 0.25 * L);
  VectorField u(lattice.n_spheres()), drift(lattice.n_spheres());
  for (std::size_t s = 0; s < lattice.n_spheres(); ++s)
    {
      // The crack faces pushed into each other, plus a random field: many contacts.
      const double push = lattice.grid_index(s)[0] <= 3 ? 0.2 * L : -0.2 * L;
      u.x[s] = push + jitter(random), u.y[s] = jitter(random), u.z[s] = jitter(random);
      drift.x[s] = 1e-3 * jitter(random), drift.y[s] = 1e-3 * jitter(random), drift.z[s] = 1e-3 * jitter(random);
    }
  std::size_t most_contacts = 0;
  const int n_evaluations = 400;
  for (int step = 0; step < n_evaluations; ++step)
    {
      // Every sphere moves at most 2.5e-4 L per evaluation: half the skin (0.15 L) after >= 600 of
      // them, so the list is rebuilt now and then and reused in between.
      for (std::size_t s = 0; s < lattice.n_spheres(); ++s)
        u.x[s] += drift.x[s], u.y[s] += drift.y[s], u.z[s] += drift.z[s];
      if (step == n_evaluations / 2) // a jump: the list must notice
        for (std::size_t s = 0; s < lattice.n_spheres(); ++s)
          u.y[s] += 0.2 * L * std::sin(1.0 * s);
      VectorField f(lattice.n_spheres());
      const PenaltyContact::Statistics stats = contact.add_forces(u, f);
      std::size_t n_expected = 0;
      const VectorField expected = all_pairs_contact_forces(lattice, u, k, n_expected);
      ASSERT_EQ(stats.n_contacts, n_expected) << "evaluation " << step;
      ASSERT_LT(largest_difference(f, expected), 1e-12 * k * L) << "evaluation " << step;
      VectorField g(lattice.n_spheres());
      every_time.add_forces(u, g);
      ASSERT_EQ(largest_difference(f, g), 0.0) << "evaluation " << step; // the skin changes no bit
      if (step % 40 == 0) // the oracle with every unbonded pair
        {
          std::size_t n_every = 0;
          const VectorField expected_every = all_pairs_contact_forces(lattice, u, k, n_every, false);
          VectorField h(lattice.n_spheres());
          ASSERT_EQ(every_pair.add_forces(u, h).n_contacts, n_every) << "evaluation " << step;
          ASSERT_LT(largest_difference(h, expected_every), 1e-12 * k * L) << "evaluation " << step;
          ASSERT_GE(n_every, n_expected) << "evaluation " << step;
        }
      most_contacts = std::max(most_contacts, n_expected);
    }
  std::printf("neighbour list: %zu builds for %d evaluations, %zu listed pairs, up to %zu contacts\n",
              contact.n_list_builds(), n_evaluations, contact.n_listed_pairs(), most_contacts);
  EXPECT_GT(most_contacts, 20u);
  EXPECT_GE(contact.n_list_builds(), 2u); // the jump
  EXPECT_LE(contact.n_list_builds(), 4u); // reused between
  EXPECT_EQ(every_time.n_list_builds(), static_cast<std::size_t>(n_evaluations));

  // Two bonded spheres pushed to 0.8 L: no contact while bonded, contact once the bond is removed,
  // at the same displacements (the list was built before the removal). (With second neighbours
  // skipped they would still not touch: their common neighbours hold them in the material.)
  VectorField v(lattice.n_spheres()), f(lattice.n_spheres());
  const std::size_t a = lattice.index(1, 2, 2), b = lattice.index(2, 2, 2);
  v.x[b] = -0.2 * L;
  EXPECT_EQ(every_pair.add_forces(v, f).n_contacts, 0u);
  lattice.remove_bond(a, 0);
  EXPECT_EQ(contact.add_forces(v, f).n_contacts, 0u);
  const PenaltyContact::Statistics after = every_pair.add_forces(v, f);
  EXPECT_EQ(after.n_contacts, 1u);
  EXPECT_NEAR(after.max_overlap, 0.2 * L, 1e-15);
}

// Two spheres 2L apart along x with the sphere between bonded to both, pushed to 0.8 L: the
// material between them is compressed, not two surfaces meeting, so no contact by default (and
// one with skip_second_neighbours = false). Across a crack the same approach is a contact in
// both modes, since every path between the faces crosses the crack.
TEST(Contact, SecondNeighboursInsideTheMaterialDoNotTouch)
{
  const double L = 1e-3, k = 1e6;
  CubicLattice lattice({{8, 5, 5}}, L, {{0, 0, 0}}, GeometryConvention::centres);
  lattice.create_bonds([&](std::size_t a, std::size_t b) { // a crack plane between x = 4 and 5
    return (lattice.grid_index(a)[0] <= 4) == (lattice.grid_index(b)[0] <= 4);
  });
  PenaltyContact skipping(lattice, k, 0.3 * L), every_pair(lattice, k, 0.3 * L, false);
  VectorField u(lattice.n_spheres()), f(lattice.n_spheres());
  const std::size_t inner = lattice.index(3, 2, 2); // (1, 2, 2) and (2, 2, 2) lie behind it
  u.x[inner] = -1.2 * L;                            // 0.8 L from (1, 2, 2)
  EXPECT_EQ(skipping.add_forces(u, f).n_contacts, 0u);
  const PenaltyContact::Statistics every = every_pair.add_forces(u, f);
  EXPECT_EQ(every.n_contacts, 1u);
  EXPECT_NEAR(every.max_overlap, 0.2 * L, 1e-15);
  // Without the bond (2, 2, 2)-(3, 2, 2) the two spheres still share bonded neighbours (e.g.
  // (2, 1, 2) by face diagonals): still inside the material.
  lattice.remove_bond(lattice.index(2, 2, 2), 0);
  EXPECT_EQ(skipping.add_forces(u, f).n_contacts, 0u);

  u.x[inner] = 0;
  const std::size_t across = lattice.index(6, 2, 2); // pushed to 0.8 L from (4, 2, 2), across the crack
  u.x[across] = -1.2 * L;
  const PenaltyContact::Statistics crack_skipping = skipping.add_forces(u, f);
  EXPECT_EQ(crack_skipping.n_contacts, every_pair.add_forces(u, f).n_contacts);
  EXPECT_EQ(crack_skipping.n_contacts, 1u); // (6, 2, 2) with (4, 2, 2)
  std::size_t n_expected = 0;
  all_pairs_contact_forces(lattice, u, k, n_expected);
  EXPECT_EQ(crack_skipping.n_contacts, n_expected);
}

TEST(Contact, EmptySitesOfAVoidTouchNothing)
{
  // A tube along x with walls one sphere thick (the sites off the y and z faces are empty). The
  // wall sphere (2, 0, 2) pushed 0.7 L into the bore lies 0.3 L from the empty site (2, 1, 2) and
  // more than L from every other site: no contact, since an empty site is no sphere.
  const double L = 1e-3, k = 1e6;
  CubicLattice lattice({{5, 5, 5}}, L, {{0, 0, 0}}, GeometryConvention::centres);
  std::vector<std::uint8_t> empty(lattice.n_spheres(), 0);
  for (std::size_t s = 0; s < lattice.n_spheres(); ++s)
    {
      const auto g = lattice.grid_index(s);
      empty[s] = g[1] > 0 && g[1] < 4 && g[2] > 0 && g[2] < 4;
    }
  lattice.set_empty_sites(empty);
  lattice.create_bonds();
  PenaltyContact contact(lattice, k, 0.3 * L);
  VectorField u(lattice.n_spheres()), f(lattice.n_spheres());
  const std::size_t wall = lattice.index(2, 0, 2);
  u.y[wall] = 0.7 * L; // 0.3 L from the empty site (2, 1, 2)
  EXPECT_EQ(contact.add_forces(u, f).n_contacts, 0u);
  std::size_t n_expected = 0;
  all_pairs_contact_forces(lattice, u, k, n_expected);
  EXPECT_EQ(n_expected, 1u); // the all-pairs search, which knows no voids, finds the empty site
  // Pushed across the whole bore (3.4 L) to the opposite wall's sphere (2, 4, 2): one contact.
  u.y[wall] = 3.4 * L;
  const PenaltyContact::Statistics across = contact.add_forces(u, f);
  EXPECT_EQ(across.n_contacts, 1u);
  EXPECT_NEAR(across.max_overlap, 0.4 * L, 1e-15);
}

TEST(Fracture, PlasticStrainCriterionTriggersBeyondItsThreshold)
{
  const double L = 1e-3, ey = 250e6 / 200e9;
  Model m = dsem_test::box_model({{5, 4, 4}}, L, 200e9, 0.3);
  m.material.plasticity = PlasticityModel::j2;
  m.constraints.push_back(fixed("x-", {{true, false, false}}));
  m.constraints.push_back(fixed("box(0, 0, 0, 0, 0, 1)", {{false, true, false}}));
  m.constraints.push_back(fixed("box(0, 0, 0, 0, 1, 0)", {{false, false, true}}));
  Constraint pull;
  pull.region = Region::parse("x+");
  pull.type = Constraint::Type::displacement;
  pull.components = {{true, false, false}};
  pull.value[0].function = [=](double t) { return t * ey * 4 * L; };
  m.constraints.push_back(pull);
  DsemSettings settings = dsem_test::settings(StiffnessModel::objective, BoundaryRule::cell, L);
  settings.critical_plastic_strain = 1e-3;
  DsemSystem system(m, settings);
  StaticNewtonSolver solver(system);
  VectorField u(system.n_spheres());
  solver.solve(1.5, u); // plastic strain 0.5 e_y = 6.25e-4 < 1e-3
  EXPECT_TRUE(solver.fracture_candidates(u).empty());
  for (double t : {2.5, 3.0, 4.0}) // 4 e_y: plastic strain 3.75e-3 everywhere
    solver.solve(t, u);
  EXPECT_EQ(solver.fracture_candidates(u).size(), system.lattice().n_bonds());
}
