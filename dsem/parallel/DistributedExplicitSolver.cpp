#include "dsem/parallel/DistributedExplicitSolver.h"

#include "dsem/base/InputError.h"
#include "dsem/base/NumberText.h"
#include "dsem/base/RunFailure.h"
#include "dsem/bonds/TangentStiffness.h"
#include "dsem/calibration/StiffnessCalibration.h"
#include "dsem/integrators/StableTimeStep.h"
#include "dsem/io/ProgressLine.h"
#include "dsem/parallel/SlabOutput.h"
#include "dsem/system/DsemSystem.h"
#include "dsem/system/SettingNames.h"

// The C interface only (dsem links MPI::MPI_C, not the deprecated C++ bindings).
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace dsem
{
  namespace
  {
    std::string text(double v) { return number_text(v, 10); }

    nlohmann::json vector_json(const std::array<double, 3> &v) { return nlohmann::json::array({v[0], v[1], v[2]}); }


    int world_size()
    {
      int n = 1;
      MPI_Comm_size(MPI_COMM_WORLD, &n);
      return n;
    }
    int world_rank()
    {
      int r = 0;
      MPI_Comm_rank(MPI_COMM_WORLD, &r);
      return r;
    }

    const char *one_rank = " (it runs on one MPI rank only: start dsemfem without mpirun -np, or with -np 1)";
  } // namespace

  void DistributedExplicitSolver::check_supported(const Model &model, const DsemSettings &settings)
  {
    auto refuse = [](const std::string &parameter, const std::string &value, const std::string &allowed) {
      throw InputError(parameter, value, allowed + one_rank);
    };
    if (model.analysis.type != Analysis::Type::dynamic)
      refuse("Analysis/type", "static", "dynamic on several MPI ranks: static DSEM solves are not distributed");
    if (model.material.plasticity != PlasticityModel::none)
      refuse("Material/plasticity", model.material.plasticity == PlasticityModel::j2 ? "j2" : "spring",
             "none on several MPI ranks: DSEM plasticity is not distributed");
    if (settings.critical_stretch > 0)
      refuse("DSEM/Fracture/critical stretch", text(settings.critical_stretch),
             "0 on several MPI ranks: DSEM fracture is not distributed");
    if (settings.critical_plastic_strain > 0)
      refuse("DSEM/Fracture/critical plastic strain", text(settings.critical_plastic_strain),
             "0 on several MPI ranks: DSEM fracture is not distributed");
    if (settings.contact)
      refuse("DSEM/Contact/enabled", "true", "false on several MPI ranks: DSEM contact is not distributed");
    if (!model.geometry.voids.empty())
      refuse("Geometry/voids", model.geometry.voids.front().text,
             "empty on several MPI ranks: voids are not distributed");
  }

  DistributedExplicitSolver::DistributedExplicitSolver(const Model &model, const DsemSettings &settings)
    : model_(model), settings_(settings)
  {
    check_supported(model_, settings_);
    if (settings_.stiffness_model == StiffnessModel::classic && model_.material.poisson_ratio > 0.25 &&
        !settings_.allow_unstable_model)
      throw InputError("DSEM/stiffness model", "classic",
                       "objective at nu = " + text(model_.material.poisson_ratio) +
                         " (classic springs need negative tangential springs for nu > 1/4 and are unstable; set "
                         "DSEM/allow unstable model = true to run them anyway)");
    const DsemSystem::LatticeGrid grid = DsemSystem::lattice_grid(model_, settings_);
    n_global_ = grid.n, spacing_ = grid.spacing, first_centre_ = grid.first_centre;
    const int n_ranks = world_size();
    if (n_global_[SlabDecomposition::choose_axis(n_global_)] < n_ranks)
      throw InputError("MPI ranks (mpirun -np)", std::to_string(n_ranks),
                       "at most " + std::to_string(n_global_[SlabDecomposition::choose_axis(n_global_)]) +
                         " for this lattice (one plane of spheres along its longest axis per rank at least)");
    decomposition_ = std::make_unique<SlabDecomposition>(n_global_, n_ranks, world_rank());
    try
      {
        interior_ = StiffnessCalibration::interior(model_.material.young_modulus, model_.material.poisson_ratio, spacing_,
                                                   settings_.stiffness_model, settings_.closure_eta);
      }
    catch (const std::invalid_argument &e)
      {
        throw InputError("DSEM/closure eta", text(settings_.closure_eta), e.what());
      }

    const SlabDecomposition &dec = *decomposition_;
    const int first = dec.first_owned_plane(), end = dec.end_owned_plane();
    // The local box with every bond and cell on it. Those touching an owned plane have the whole
    // lattice's stiffness; the others act on border spheres only, whose forces are never used, so
    // they are left as the box classifies them (switching them off would cost 18 doubles per
    // sphere in LatticeStiffness's scale factors).
    slab_ = std::make_unique<SlabLattice>(dec.axis(), n_global_, dec.first_local_plane(), dec.end_local_plane(), spacing_,
                                          first_centre_, settings_.convention, interior_, settings_.stiffness_model,
                                          settings_.boundary_rule, SlabLattice::Keep(), refine(), bond_filter());
    // The border planes below and above the owned ones store terms whose energy is not this
    // rank's: windows with just those terms take it off again (see make_correction).
    if (dec.first_local_plane() < first)
      lower_correction_ = make_correction(dec.first_local_plane(), first, dec.first_local_plane(),
                                          std::min(dec.end_local_plane(), first + 2));
    if (end < dec.end_local_plane())
      upper_correction_ =
        make_correction(end, dec.end_local_plane(), std::max(dec.first_local_plane(), end - 2), dec.end_local_plane());

    if (dec.has_lower_neighbour())
      bottom_owned_plane_ = dec.plane_spheres(first), lower_ghost_plane_ = dec.plane_spheres(first - 1);
    if (dec.has_upper_neighbour())
      top_owned_plane_ = dec.plane_spheres(end - 1), upper_ghost_plane_ = dec.plane_spheres(end);
    const std::size_t n = dec.n_local_spheres();
    owned_flags_.assign(n, 0);
    for (std::size_t s = 0; s < n; ++s)
      if (dec.is_owned(s))
        {
          if (owned_ranges_.empty() || owned_ranges_.back().second != s)
            owned_ranges_.emplace_back(s, s + 1);
          else
            ++owned_ranges_.back().second;
          owned_.push_back(s), owned_flags_[s] = 1;
        }
    check_cracks();
    build_masses();
    build_constraints();
    build_loads();
    for (const NamedRegion &p : model_.output.probes)
      {
        NamedSet set{p.name, {}, 0};
        set.spheres = select(p.region, "Output/probes", set.n_global);
        probes_.push_back(std::move(set));
      }
    for (const NamedRegion &r : model_.output.reactions)
      {
        NamedSet set{r.name, {}, 0};
        set.spheres = select(r.region, "Output/reactions", set.n_global);
        reactions_.push_back(std::move(set));
      }
    std::size_t ignored;
    for (const InitialVelocity &v : model_.initial_velocities)
      select(v.region, "Initial conditions/velocity", ignored);

    // The time step as DsemSimulation chooses and checks it.
    time_step_bound_ = StableTimeStep::bound(omega_max_bound(), settings_);
    const double interior_step = spacing_ / std::sqrt(model_.material.p_wave_modulus() / model_.material.density);
    time_step_ = StableTimeStep::choose(model_.analysis, settings_, time_step_bound_, interior_step);

    has_loads_ = !model_.loads.pressures.empty() || !model_.loads.forces.empty() || model_.loads.body_force[0] != 0 ||
                 model_.loads.body_force[1] != 0 || model_.loads.body_force[2] != 0;
    keeps_old_force_ = settings_.damping == Damping::adaptive ||
                       (settings_.damping == Damping::rayleigh && settings_.rayleigh_beta > 0);
    // A whole number of steps to the end time (DsemSimulation::run_dynamic).
    dt_ = model_.analysis.end_time / std::ceil(model_.analysis.end_time / time_step_ - 1e-9);
  }

  DistributedExplicitSolver::~DistributedExplicitSolver() = default;

  CubicLattice::Point DistributedExplicitSolver::position(const CubicLattice::Index3 &g) const
  {
    // As CubicLattice::reference_position of the whole lattice, so that cracks cut the same bonds.
    return {{first_centre_[0] + g[0] * spacing_, first_centre_[1] + g[1] * spacing_, first_centre_[2] + g[2] * spacing_}};
  }

  SlabLattice::BondFilter DistributedExplicitSolver::bond_filter() const
  {
    if (model_.geometry.cracks.empty())
      return {};
    return [this](const CubicLattice::Index3 &a, const CubicLattice::Index3 &b) {
      const CubicLattice::Point p = position(a), q = position(b);
      for (const Crack &c : model_.geometry.cracks)
        if (c.cuts(p, q))
          return false;
      return true;
    };
  }

  void DistributedExplicitSolver::check_cracks() const
  {
    // A crack that cuts no bond of the whole lattice is a mistake in the scene (DsemSystem's
    // check): each rank looks at the bonds its owned spheres store.
    for (const Crack &c : model_.geometry.cracks)
      {
        int cuts = 0, any = 0;
        for (std::size_t i = 0; i < owned_.size() && !cuts; ++i)
          for (int d = 0; d < CubicLattice::n_directions && !cuts; ++d)
            {
              const CubicLattice::Index3 g = slab_->global_grid(owned_[i]);
              const auto &e = CubicLattice::directions()[d];
              const CubicLattice::Index3 h{{g[0] + e[0], g[1] + e[1], g[2] + e[2]}};
              if (h[0] >= 0 && h[1] >= 0 && h[2] >= 0 && h[0] < n_global_[0] && h[1] < n_global_[1] && h[2] < n_global_[2])
                cuts = c.cuts(position(g), position(h));
            }
        MPI_Allreduce(&cuts, &any, 1, MPI_INT, MPI_LOR, MPI_COMM_WORLD);
        if (!any)
          throw InputError("Geometry/cracks", c.text,
                           "a crack inside the body that crosses at least one bond (this one is outside the body "
                           "or shorter than the lattice spacing " + text(spacing_) + ")");
      }
  }

  SlabLattice::Refine DistributedExplicitSolver::refine()
  {
    DsemSystem::LatticeGrid grid;
    grid.n = n_global_, grid.spacing = spacing_, grid.first_centre = first_centre_;
    return [this, grid](LatticeStiffness &stiffness, const CubicLattice::Index3 &offset) {
      const DsemSystem::Refinements r = DsemSystem::refine_stiffness(stiffness, model_, settings_, interior_, grid, offset);
      layer_factors_ = r.layer_factors;
      class_factors_ = r.class_factors;
    };
  }

  std::unique_ptr<DistributedExplicitSolver::Correction>
  DistributedExplicitSolver::make_correction(int first_storage, int end_storage, int first, int end)
  {
    // The bonds and cells stored on the border planes [first_storage, end_storage), on a window
    // [first, end) of the local box: it has the same planes within two of each of them on both
    // sides (or the same end of the box), so LatticeStiffness and the refinements (sphere classes
    // of their spheres for the seed rule) give them the slab's stiffness and the kernel the
    // slab's energy of them.
    const SlabDecomposition &dec = *decomposition_;
    auto c = std::make_unique<Correction>();
    c->slab = std::make_unique<SlabLattice>(
      dec.axis(), n_global_, first, end, spacing_, first_centre_, settings_.convention, interior_,
      settings_.stiffness_model, settings_.boundary_rule,
      [=](int, int, int at) { return at >= first_storage && at < end_storage; }, refine(), bond_filter());
    const CubicLattice &window = c->slab->lattice();
    c->map.resize(window.n_spheres());
    for (std::size_t s = 0; s < window.n_spheres(); ++s)
      {
        CubicLattice::Index3 g = window.grid_index(s);
        g[dec.axis()] += first;
        c->map[s] = dec.local_index(g);
      }
    c->u.resize(window.n_spheres());
    c->f.resize(window.n_spheres());
    return c;
  }

  CubicLattice::Point DistributedExplicitSolver::reference_position(std::size_t local) const
  {
    // From the global grid index, as CubicLattice computes it for the whole lattice.
    const CubicLattice::Index3 g = decomposition_->global_grid(local);
    return {{first_centre_[0] + g[0] * spacing_, first_centre_[1] + g[1] * spacing_, first_centre_[2] + g[2] * spacing_}};
  }

  std::vector<std::size_t> DistributedExplicitSolver::select(const Region &region, const std::string &parameter,
                                                             std::size_t &n_global) const
  {
    const SlabDecomposition &dec = *decomposition_;
    std::vector<std::size_t> spheres;
    switch (region.kind)
      {
      case Region::Kind::all: spheres = owned_; break;
      case Region::Kind::face:
        for (std::size_t s : owned_)
          if (dec.global_grid(s)[region.axis] == (region.side ? n_global_[region.axis] - 1 : 0))
            spheres.push_back(s);
        break;
      case Region::Kind::box:
        for (std::size_t s : owned_)
          if (region.box_contains(reference_position(s), 1e-6 * spacing_))
            spheres.push_back(s);
        break;
      case Region::Kind::point:
        {
          // The nearest sphere of the whole lattice (the lowest global index among equals).
          struct Candidate
          {
            double distance2;
            double index; // global index (exact in a double below 2^53)
          };
          Candidate best{std::numeric_limits<double>::infinity(), 0};
          std::size_t best_local = 0;
          for (std::size_t s : owned_)
            {
              const auto x = reference_position(s);
              double d2 = 0;
              for (int d = 0; d < 3; ++d)
                d2 += (x[d] - region.lower[d]) * (x[d] - region.lower[d]);
              const double gi = static_cast<double>(dec.global_index(s));
              if (d2 < best.distance2 || (d2 == best.distance2 && gi < best.index))
                best = {d2, gi}, best_local = s;
            }
          std::vector<Candidate> all(dec.n_ranks());
          MPI_Allgather(&best, 2, MPI_DOUBLE, all.data(), 2, MPI_DOUBLE, MPI_COMM_WORLD);
          Candidate winner = all[0];
          for (const Candidate &c : all)
            if (c.distance2 < winner.distance2 || (c.distance2 == winner.distance2 && c.index < winner.index))
              winner = c;
          if (winner.distance2 == best.distance2 && winner.index == best.index && !owned_.empty())
            spheres.push_back(best_local);
          break;
        }
      }
    unsigned long long local = spheres.size(), total = 0;
    MPI_Allreduce(&local, &total, 1, MPI_UNSIGNED_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
    if (total == 0)
      throw InputError(parameter, region.text, "a region that contains at least one sphere");
    n_global = static_cast<std::size_t>(total);
    return spheres;
  }

  void DistributedExplicitSolver::build_masses()
  {
    const CubicLattice &lat = slab_->lattice();
    const double cube = spacing_ * spacing_ * spacing_;
    const std::size_t n = lat.n_spheres();
    mass_.resize(n), inv_mass_.resize(n), volume_.resize(n);
    for (std::size_t s = 0; s < n; ++s)
      {
        // Owned volume as in DsemSystem; the border keeps all cells around an owned sphere.
        volume_[s] = settings_.convention == GeometryConvention::centres ? cube * lat.n_geometric_cells_around(s) / 8.0
                                                                         : cube;
        mass_[s] = model_.material.density * volume_[s];
        inv_mass_[s] = 1.0 / mass_[s];
      }
  }

  void DistributedExplicitSolver::build_constraints()
  {
    const std::size_t n_dofs = 3 * slab_->lattice().n_spheres();
    constrained_.assign(n_dofs, 0);
    std::vector<long> slot(n_dofs, -1);
    const std::string parameter = "Boundary conditions/constraints";
    for (const Constraint &c : model_.constraints)
      {
        std::size_t ignored;
        for (std::size_t s : select(c.region, parameter, ignored))
          for (int d = 0; d < 3; ++d)
            {
              if (!c.components[d])
                continue;
              const std::size_t dof = 3 * s + d;
              const DofConstraint entry{dof, c.type, c.type == Constraint::Type::fixed ? nullptr : &c.value[d]};
              // A later constraint on the same component replaces an earlier one.
              if (slot[dof] >= 0)
                constraints_[slot[dof]] = entry;
              else
                {
                  slot[dof] = static_cast<long>(constraints_.size());
                  constraints_.push_back(entry);
                }
              constrained_[dof] = 1;
            }
      }
    reaction_.assign(constraints_.size(), 0.0);
    v_constrained_old_.assign(constraints_.size(), 0.0);
  }

  void DistributedExplicitSolver::build_loads()
  {
    const bool centres = settings_.convention == GeometryConvention::centres;
    for (const PressureLoad &p : model_.loads.pressures)
      {
        PressureSet set;
        std::size_t ignored;
        set.spheres = select(p.face, "Loads/pressure", ignored);
        set.axis = p.face.axis;
        set.outward = p.face.side ? 1.0 : -1.0;
        set.value = &p.value;
        // Tributary areas of the whole face (DsemSystem::build_loads).
        for (std::size_t s : set.spheres)
          {
            const auto g = decomposition_->global_grid(s);
            double area = spacing_ * spacing_;
            if (centres)
              for (int d = 0; d < 3; ++d)
                if (d != set.axis && (g[d] == 0 || g[d] == n_global_[d] - 1))
                  area *= 0.5;
            set.area.push_back(area);
          }
        pressures_.push_back(std::move(set));
      }
    for (const RegionForce &f : model_.loads.forces)
      {
        ForceSet set{{}, 0, &f.value};
        set.spheres = select(f.region, "Loads/forces", set.n_global);
        forces_.push_back(std::move(set));
      }
  }

  double DistributedExplicitSolver::omega_max_bound() const
  {
    // DsemSystem::omega_max_bound on the owned dofs: Gershgorin row sums of M^-1 K at the
    // reference (an owned row gets exactly the bonds and cells touching its sphere, all with the
    // whole lattice's stiffness), then the largest over all ranks. Rows are accumulated in the
    // whole lattice's order, so the bound is the one-rank bound bit for bit.
    const std::vector<double> row = TangentStiffness::absolute_row_sums(slab_->stiffness());
    double omega2 = 0;
    for (std::size_t s : owned_)
      for (int a = 0; a < 3; ++a)
        omega2 = std::max(omega2, row[3 * s + a] / mass_[s]);
    double global = 0;
    MPI_Allreduce(&omega2, &global, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
    return std::sqrt(global);
  }

  void DistributedExplicitSolver::exchange_ghosts(VectorField &field) const
  {
    // Outermost owned planes to the neighbours, their planes into the ghost planes: upwards, then
    // downwards. MPI_PROC_NULL stands for a missing neighbour.
    const SlabDecomposition &dec = *decomposition_;
    const int rank = static_cast<int>(dec.rank());
    const int lower = dec.has_lower_neighbour() ? rank - 1 : MPI_PROC_NULL;
    const int upper = dec.has_upper_neighbour() ? rank + 1 : MPI_PROC_NULL;
    auto pass = [&](const std::vector<std::size_t> &send, int to, const std::vector<std::size_t> &receive, int from,
                    int tag) {
      std::vector<double> &out = send_buffer_, &in = receive_buffer_;
      out.resize(3 * send.size()), in.resize(3 * receive.size());
      for (std::size_t i = 0; i < send.size(); ++i)
        for (int d = 0; d < 3; ++d)
          out[3 * i + d] = field.component(d)[send[i]];
      MPI_Sendrecv(out.data(), static_cast<int>(out.size()), MPI_DOUBLE, to, tag, in.data(),
                   static_cast<int>(in.size()), MPI_DOUBLE, from, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      for (std::size_t i = 0; i < receive.size(); ++i)
        for (int d = 0; d < 3; ++d)
          field.component(d)[receive[i]] = in[3 * i + d];
    };
    pass(top_owned_plane_, upper, lower_ghost_plane_, lower, 71);
    pass(bottom_owned_plane_, lower, upper_ghost_plane_, upper, 72);
  }

  std::vector<double> DistributedExplicitSolver::sum_over_ranks(const std::vector<double> &values) const
  {
    const std::size_t n = values.size();
    std::vector<double> all(n * decomposition_->n_ranks());
    MPI_Allgather(values.data(), static_cast<int>(n), MPI_DOUBLE, all.data(), static_cast<int>(n), MPI_DOUBLE,
                  MPI_COMM_WORLD);
    std::vector<double> sum(n, 0.0);
    for (unsigned int r = 0; r < decomposition_->n_ranks(); ++r)
      for (std::size_t i = 0; i < n; ++i)
        sum[i] += all[r * n + i];
    return sum;
  }

  double DistributedExplicitSolver::compute_forces()
  {
    exchange_ghosts(u_);
    double strain = slab_->force().compute(u_, f_int_);
    for (Correction *c : {lower_correction_.get(), upper_correction_.get()})
      if (c)
        {
          for (std::size_t s = 0; s < c->map.size(); ++s)
            c->u.x[s] = u_.x[c->map[s]], c->u.y[s] = u_.y[c->map[s]], c->u.z[s] = u_.z[c->map[s]];
          strain -= c->slab->force().compute(c->u, c->f);
        }
    if (has_loads_)
      external_force(time_, f_ext_);
    return strain;
  }

  void DistributedExplicitSolver::external_force(double t, VectorField &f) const
  {
    f.fill(0.0);
    for (const PressureSet &p : pressures_)
      {
        const double value = (*p.value)(t);
        std::vector<double> &component = f.component(p.axis);
        for (std::size_t i = 0; i < p.spheres.size(); ++i)
          component[p.spheres[i]] -= p.outward * value * p.area[i];
      }
    for (const ForceSet &set : forces_)
      {
        const double share = 1.0 / set.n_global;
        for (int d = 0; d < 3; ++d)
          {
            const double value = (*set.value)[d](t) * share;
            std::vector<double> &component = f.component(d);
            for (std::size_t s : set.spheres)
              component[s] += value;
          }
      }
    const auto &b = model_.loads.body_force;
    if (b[0] != 0 || b[1] != 0 || b[2] != 0)
      {
        const double factor = model_.loads.body_force_factor(t);
        for (std::size_t s : owned_)
          {
            f.x[s] += factor * b[0] * volume_[s];
            f.y[s] += factor * b[1] * volume_[s];
            f.z[s] += factor * b[2] * volume_[s];
          }
      }
  }

  template <Damping damping>
  void DistributedExplicitSolver::kick_free(double c_adaptive, KickSums &sums)
  {
    // ExplicitIntegrator::kick_free on the owned spheres.
    const double dt = dt_, alpha = settings_.rayleigh_alpha, beta = settings_.rayleigh_beta;
    const double cundall = settings_.cundall_alpha;
    for (int d = 0; d < 3; ++d)
      {
        double *v = v_.component(d).data();
        const double *fi = f_int_.component(d).data();
        const double *fe = has_loads_ ? f_ext_.component(d).data() : nullptr;
        const double *fo = keeps_old_force_ ? f_int_old_.component(d).data() : nullptr;
        double diss = 0, ke = 0, kes = 0, w = 0, w_next = 0;
        for (const auto &[begin, end] : owned_ranges_)
          for (std::size_t s = begin; s < end; ++s)
            {
              const double v_minus = v[s];
              const double external = fe ? fe[s] : 0.0;
              double F = fi[s] + external;
              double v_plus;
              const bool fixed = constrained_[3 * s + d] != 0;
              if constexpr (damping == Damping::none)
                v_plus = v_minus + dt * F * inv_mass_[s];
              else if constexpr (damping == Damping::rayleigh)
                {
                  const double f_beta = fo ? beta * (fi[s] - fo[s]) / dt : 0.0;
                  F += f_beta;
                  v_plus = ((1 - 0.5 * alpha * dt) * v_minus + dt * F * inv_mass_[s]) / (1 + 0.5 * alpha * dt);
                  const double v_mid = 0.5 * (v_minus + v_plus);
                  diss += fixed ? 0.0 : dt * (alpha * mass_[s] * v_mid * v_mid - f_beta * v_mid);
                }
              else if constexpr (damping == Damping::cundall)
                {
                  const double sign = v_minus > 0 ? 1.0 : (v_minus < 0 ? -1.0 : 0.0);
                  const double f_damp = -cundall * std::abs(F) * sign;
                  v_plus = v_minus + dt * (F + f_damp) * inv_mass_[s];
                  diss -= fixed ? 0.0 : dt * f_damp * 0.5 * (v_minus + v_plus);
                }
              else
                {
                  v_plus = ((2 - c_adaptive * dt) * v_minus + 2 * dt * F * inv_mass_[s]) / (2 + c_adaptive * dt);
                  const double v_mid = 0.5 * (v_minus + v_plus);
                  diss += fixed ? 0.0 : dt * c_adaptive * mass_[s] * v_mid * v_mid;
                }
              w += 0.5 * external * dt * v_minus;
              if (fixed)
                v_plus = v_minus;
              const double mean = 0.5 * (v_minus + v_plus);
              ke += 0.5 * mass_[s] * mean * mean;
              kes += 0.5 * mass_[s] * v_minus * v_plus;
              w_next += 0.5 * external * dt * v_plus;
              v[s] = v_plus;
            }
        sums.dissipation += diss, sums.kinetic += ke, sums.kinetic_staggered += kes, sums.work += w;
        sums.pending_work += w_next;
      }
  }

  DistributedExplicitSolver::KickSums DistributedExplicitSolver::kick()
  {
    KickSums sums;
    // Adaptive dynamic relaxation (ExplicitIntegrator::kick): the damping from the local
    // stiffness estimate summed over all ranks, so every rank uses the same coefficient.
    double c_adaptive = 0;
    if (settings_.damping == Damping::adaptive)
      {
        std::vector<double> local(2, 0.0);
        for (int d = 0; d < 3; ++d)
          for (std::size_t s : owned_)
            {
              const double u = u_.component(d)[s], v = v_.component(d)[s];
              if (constrained_[3 * s + d] || v == 0.0)
                continue;
              const double k = -(f_int_.component(d)[s] - f_int_old_.component(d)[s]) * inv_mass_[s] / (dt_ * v);
              local[0] += u * u * k;
              local[1] += u * u;
            }
        const std::vector<double> total = sum_over_ranks(local);
        if (total[1] > 0 && total[0] > 0)
          c_adaptive = std::min(2.0 * std::sqrt(total[0] / total[1]), 1.9 / dt_);
      }
    switch (settings_.damping)
      {
      case Damping::rayleigh: kick_free<Damping::rayleigh>(c_adaptive, sums); break;
      case Damping::cundall: kick_free<Damping::cundall>(c_adaptive, sums); break;
      case Damping::adaptive: kick_free<Damping::adaptive>(c_adaptive, sums); break;
      default: kick_free<Damping::none>(c_adaptive, sums); break;
      }
    // Supports as in ExplicitIntegrator::kick: prescribed motion over the coming step, reactions
    // with the inertia of that motion.
    const double dt = dt_, t_next = time_ + dt;
    for (std::size_t c = 0; c < constraints_.size(); ++c)
      {
        const DofConstraint &k = constraints_[c];
        const int d = k.dof % 3;
        const std::size_t s = k.dof / 3;
        double &v = v_.component(d)[s];
        const double v_minus = v;
        if (k.type == Constraint::Type::velocity)
          v = (*k.value)(time_ + 0.5 * dt);
        else
          v = ((k.value ? (*k.value)(t_next) : 0.0) - u_.component(d)[s]) / dt;
        const double acceleration = (v - v_constrained_old_[c]) / dt;
        const double external = has_loads_ ? f_ext_.component(d)[s] : 0.0;
        reaction_[c] = mass_[s] * acceleration - f_int_.component(d)[s] - external;
        v_constrained_old_[c] = v;
        sums.pending_work += 0.5 * ((reaction_[c] + external) * v - external * v_minus) * dt;
        const double mean = 0.5 * (v_minus + v);
        sums.kinetic += 0.5 * mass_[s] * (mean * mean - v_minus * v_minus);
        sums.kinetic_staggered += 0.5 * mass_[s] * (v_minus * v - v_minus * v_minus);
        sums.work += 0.5 * reaction_[c] * dt * v_minus;
      }
    for (const DofConstraint &k : constraints_)
      {
        const double v = v_.component(k.dof % 3)[k.dof / 3];
        sums.kinetic_constrained += 0.5 * mass_[k.dof / 3] * v * v;
      }
    return sums;
  }

  void DistributedExplicitSolver::initialize()
  {
    const std::size_t n = slab_->lattice().n_spheres();
    u_.resize(n), v_.resize(n), f_int_.resize(n);
    if (has_loads_)
      f_ext_.resize(n);
    if (keeps_old_force_)
      f_int_old_.resize(n);
    for (const InitialVelocity &iv : model_.initial_velocities)
      {
        std::size_t ignored;
        for (std::size_t s : select(iv.region, "Initial conditions/velocity", ignored))
          v_.set(s, iv.value);
      }
    time_ = 0, n_steps_ = 0;
    for (const DofConstraint &c : constraints_)
      if (c.type != Constraint::Type::velocity)
        u_.component(c.dof % 3)[c.dof / 3] = c.value ? (*c.value)(time_) : 0.0;
    const double strain = compute_forces();
    if (keeps_old_force_)
      f_int_old_ = f_int_;
    double kinetic = 0;
    for (int d = 0; d < 3; ++d)
      for (std::size_t s : owned_)
        {
          double &v = v_.component(d)[s];
          kinetic += 0.5 * mass_[s] * v * v;
          if (!constrained_[3 * s + d])
            v -= 0.5 * dt_ * (f_int_.component(d)[s] + (has_loads_ ? f_ext_.component(d)[s] : 0.0)) * inv_mass_[s];
        }
    for (std::size_t c = 0; c < constraints_.size(); ++c)
      v_constrained_old_[c] = v_.component(constraints_[c].dof % 3)[constraints_[c].dof / 3];
    const KickSums k = kick();
    const std::vector<double> total =
      sum_over_ranks({strain, kinetic, k.kinetic, k.kinetic_staggered, k.kinetic_constrained, k.pending_work});
    pending_work_ = total[5];
    energies_ = EnergyBalance{};
    energies_.strain = total[0];
    energies_.kinetic = total[2];
    energies_.kinetic_staggered = total[3];
    kinetic_free_ = std::max(0.0, total[2] - total[4]);
    energies_.initial = energies_.kinetic_staggered + energies_.strain;
    energies_.energy_in = total[1] + std::abs(energies_.strain);
    energies_.peak_strain = energies_.strain;
  }

  void DistributedExplicitSolver::step()
  {
    const double dt = dt_;
    double work = 0;
    for (int d = 0; d < 3; ++d)
      {
        double *u = u_.component(d).data();
        const double *v = v_.component(d).data();
        const double *fe = has_loads_ ? f_ext_.component(d).data() : nullptr;
        double w = 0;
        for (const auto &[begin, end] : owned_ranges_)
          {
            for (std::size_t s = begin; s < end; ++s)
              u[s] += dt * v[s];
            if (fe)
              for (std::size_t s = begin; s < end; ++s)
                w += 0.5 * fe[s] * dt * v[s];
          }
        work += w;
      }
    for (std::size_t c = 0; c < constraints_.size(); ++c)
      {
        const std::size_t dof = constraints_[c].dof;
        work += 0.5 * reaction_[c] * dt * v_.component(dof % 3)[dof / 3];
      }
    if (keeps_old_force_)
      f_int_old_ = f_int_;
    time_ += dt;
    const double strain = compute_forces();
    const KickSums k = kick();
    const std::vector<double> total = sum_over_ranks(
      {strain, work + k.work, k.dissipation, k.kinetic, k.kinetic_staggered, k.kinetic_constrained, k.pending_work});
    pending_work_ = total[6];
    energies_.strain = total[0];
    energies_.kinetic = total[3];
    energies_.kinetic_staggered = total[4];
    kinetic_free_ = std::max(0.0, total[3] - total[5]);
    energies_.dissipated += total[2];
    energies_.external_work += total[1];
    energies_.energy_in += std::abs(total[1]);
    energies_.peak_strain = std::max(energies_.peak_strain, energies_.strain);
    ++n_steps_;
    check_stability();
  }

  void DistributedExplicitSolver::check_stability() const
  {
    // The totals are the same on every rank, so all ranks stop together.
    const double positive_energy = kinetic_free_ + std::abs(energies_.strain);
    const double limit = settings_.energy_growth_limit;
    const double energy_in = energies_.energy_in + std::abs(pending_work_);
    const bool finite = std::isfinite(positive_energy) && std::isfinite(energies_.kinetic);
    if (finite && !(positive_energy > limit * energy_in))
      return;
    // The sphere with the largest (or a non-finite) velocity over all ranks.
    double local[2] = {-1, 0};
    for (std::size_t s : owned_)
      {
        double speed = std::abs(v_.x[s]) + std::abs(v_.y[s]) + std::abs(v_.z[s]);
        if (!std::isfinite(speed))
          speed = std::numeric_limits<double>::max();
        if (speed > local[0])
          local[0] = speed, local[1] = static_cast<double>(decomposition_->global_index(s));
      }
    std::vector<double> all(2 * decomposition_->n_ranks());
    MPI_Allgather(local, 2, MPI_DOUBLE, all.data(), 2, MPI_DOUBLE, MPI_COMM_WORLD);
    std::size_t worst = 0;
    double worst_speed = -1;
    for (std::size_t r = 0; r < decomposition_->n_ranks(); ++r)
      if (all[2 * r] > worst_speed)
        worst_speed = all[2 * r], worst = static_cast<std::size_t>(all[2 * r + 1]);
    const std::size_t g[3] = {worst % n_global_[0], (worst / n_global_[0]) % n_global_[1],
                              worst / (static_cast<std::size_t>(n_global_[0]) * n_global_[1])};
    std::ostringstream out;
    out.precision(4);
    out << "unstable explicit integration at step " << n_steps_ << " (t = " << time_ << "): ";
    if (finite)
      out << "the energy of the lattice (" << positive_energy << " J) exceeds " << limit << " x the energy put in ("
          << energy_in << " J)";
    else
      out << "non-finite velocities or energy";
    out << "; worst sphere " << worst << " at grid (" << g[0] << ", " << g[1] << ", " << g[2] << "), x = ("
        << first_centre_[0] + g[0] * spacing_ << ", " << first_centre_[1] + g[1] * spacing_ << ", "
        << first_centre_[2] + g[2] * spacing_ << "); time step " << dt_ << " s vs stability bound " << time_step_bound_
        << " s; suggested time step " << std::min(0.5 * dt_, 0.9 * time_step_bound_) << " s";
    throw RunFailure(out.str());
  }

  std::array<double, 3> DistributedExplicitSolver::reaction(const NamedSet &set) const
  {
    std::vector<char> wanted(owned_flags_.size(), 0);
    for (std::size_t s : set.spheres)
      wanted[s] = 1;
    std::vector<double> r(3, 0.0);
    for (std::size_t c = 0; c < constraints_.size(); ++c)
      if (wanted[constraints_[c].dof / 3])
        r[constraints_[c].dof % 3] += reaction_[c];
    const std::vector<double> total = sum_over_ranks(r);
    return {{total[0], total[1], total[2]}};
  }

  std::array<double, 3> DistributedExplicitSolver::mean_displacement(const NamedSet &set) const
  {
    std::vector<double> m(3, 0.0);
    for (std::size_t s : set.spheres)
      m[0] += u_.x[s], m[1] += u_.y[s], m[2] += u_.z[s];
    const std::vector<double> total = sum_over_ranks(m);
    return {{total[0] / set.n_global, total[1] / set.n_global, total[2] / set.n_global}};
  }

  VectorField DistributedExplicitSolver::velocity() const
  {
    VectorField v = v_;
    for (int d = 0; d < 3; ++d)
      for (std::size_t s : owned_)
        if (!constrained_[3 * s + d])
          v.component(d)[s] -= 0.5 * dt_ * (f_int_.component(d)[s] + (has_loads_ ? f_ext_.component(d)[s] : 0.0)) *
                               inv_mass_[s];
    return v;
  }

  void DistributedExplicitSolver::run(RunFolder &folder, nlohmann::json &summary)
  {
    const SlabDecomposition &dec = *decomposition_;
    const CubicLattice &lat = slab_->lattice();
    const double end_time = model_.analysis.end_time;
    const std::size_t n_steps = static_cast<std::size_t>(std::llround(end_time / dt_));

    // What the lattice is, counted over the ranks: spheres, bonds and cells each once (where stored).
    std::vector<double> counts(8, 0.0);
    for (std::size_t s : owned_)
      {
        ++counts[static_cast<int>(lat.sphere_class(s))];
        for (int d = 0; d < CubicLattice::n_directions; ++d)
          counts[5] += lat.has_bond(s, d);
        counts[6] += lat.has_cell(s);
        counts[7] += mass_[s];
      }
    const std::vector<double> totals = sum_over_ranks(counts);
    const double n_spheres = double(n_global_[0]) * n_global_[1] * n_global_[2];
    const double interior_step = spacing_ / std::sqrt(model_.material.p_wave_modulus() / model_.material.density);
    nlohmann::json d;
    d["n_spheres"] = static_cast<std::size_t>(n_spheres);
    d["n_bonds"] = static_cast<std::size_t>(totals[5]);
    d["n_cells"] = static_cast<std::size_t>(totals[6]);
    d["grid"] = {n_global_[0], n_global_[1], n_global_[2]};
    d["spacing"] = spacing_;
    d["radius"] = 0.5 * spacing_;
    d["convention"] = name_of(settings_.convention);
    d["stiffness_model"] = name_of(settings_.stiffness_model);
    d["boundary_rule"] = name_of(settings_.boundary_rule);
    d["class_counts"] = {{"interior", std::size_t(totals[0])}, {"surface", std::size_t(totals[1])},
                         {"edge", std::size_t(totals[2])},     {"corner", std::size_t(totals[3])},
                         {"other", std::size_t(totals[4])}};
    d["boundary_fraction"] = 1.0 - totals[0] / n_spheres;
    d["springs"] = {{"kn_edge", interior_.kn_edge}, {"ks_edge", interior_.ks_edge},
                    {"kn_diagonal", interior_.kn_diagonal}, {"ks_diagonal", interior_.ks_diagonal},
                    {"volumetric_modulus", interior_.volumetric_modulus}};
    d["total_mass"] = totals[7];
    if (!layer_factors_.empty())
      d["layer_factors"] = layer_factors_;
    if (settings_.boundary_rule == BoundaryRule::seed)
      d["class_factors"] = class_factors_;
    d["time_step_bound"] = time_step_bound_;
    d["interior_critical_step"] = interior_step;
    d["time_step"] = time_step_;
    const char *axis_name[3] = {"x", "y", "z"};
    nlohmann::json planes = nlohmann::json::array();
    for (unsigned int r = 0; r < dec.n_ranks(); ++r)
      planes.push_back({dec.first_owned_plane(r), dec.end_owned_plane(r)});
    d["mpi"] = {{"ranks", dec.n_ranks()}, {"axis", axis_name[dec.axis()]}, {"owned_planes", planes}};
    summary["dsem"] = d;
    folder.message(format("DSEM lattice: %.0f spheres (%.0f x ", n_spheres, n_global_[0]) +
                   format("%.0f x %.0f), ", n_global_[1], n_global_[2]) +
                   format("L = %.6g m, %.0f bonds, ", spacing_, totals[5]) +
                   format("%.1f%% boundary spheres", 100.0 * d["boundary_fraction"].get<double>()));
    folder.message(std::string("DSEM model: ") + name_of(settings_.stiffness_model) + " springs, " +
                   name_of(settings_.boundary_rule) + " boundary rule, " + name_of(settings_.convention) +
                   " convention");
    folder.message(format("DSEM on %.0f MPI ranks: slabs of lattice planes along ", dec.n_ranks()) + axis_name[dec.axis()] +
                   format(" (%.0f planes; ghost planes exchanged every step)", dec.n_planes()));
    folder.message(format("time step %.6g s = %.3g x rigorous bound ", time_step_, time_step_ / time_step_bound_) +
                   format("%.6g s (interior L/c_P = %.6g s)", time_step_bound_, interior_step));

    std::vector<std::string> columns{"step",       "time",          "kinetic",      "strain",       "external_work",
                                     "dissipated", "balance_error", "plastic_work", "broken_bonds", "max_contact_overlap",
                                     "contacts"};
    for (const NamedSet &p : probes_)
      for (const char *c : {"ux", "uy", "uz"})
        columns.push_back(p.name + "_" + c);
    for (const NamedSet &r : reactions_)
      for (const char *c : {"fx", "fy", "fz"})
        columns.push_back(r.name + "_" + c);
    std::vector<double> sphere_class(lat.n_spheres());
    for (std::size_t s = 0; s < lat.n_spheres(); ++s)
      sphere_class[s] = static_cast<double>(lat.sphere_class(s));
    SlabOutput output(folder, dec, owned_, spacing_, first_centre_, columns, model_.output.write_fields, sphere_class,
                      mass_, volume_);
    auto write_fields = [&]() {
      std::vector<double> stress;
      if (model_.output.write_fields)
        slab_->force().sphere_stress(u_, volume_, stress);
      output.write_fields(time_, u_, velocity(), f_int_, stress);
    };
    initialize();
    const std::size_t field_every = std::max<std::size_t>(1, n_steps / model_.output.n_field_outputs);
    const std::size_t history_every = std::max<std::size_t>(1, n_steps / model_.output.n_history_outputs);
    auto history = [&]() {
      std::vector<double> row{double(n_steps_),
                              time_,
                              energies_.kinetic,
                              energies_.strain,
                              energies_.external_work,
                              energies_.dissipated,
                              energies_.relative_balance_error(),
                              0.0,
                              0.0,
                              0.0,
                              0.0};
      for (const NamedSet &p : probes_)
        for (double v : mean_displacement(p))
          row.push_back(v);
      for (const NamedSet &r : reactions_)
        for (double v : reaction(r))
          row.push_back(v);
      output.write_history(row);
    };
    auto balance_text = [&]() {
      const EnergyBalance &e = energies_;
      return format("E_kin %.3e  E_strain %.3e  W_ext %.3e  ", e.kinetic, e.strain, e.external_work) +
             format("balance err %.2e", e.relative_balance_error());
    };
    folder.message(format("dynamic analysis: %.0f steps of %.6g s to t = %.6g s", double(n_steps), dt_, end_time));
    std::unique_ptr<ProgressLine> progress;
    if (dec.rank() == 0)
      progress = std::make_unique<ProgressLine>("dsem", end_time);
    write_fields();
    history();
    double max_balance_error = 0;
    const auto start = std::chrono::steady_clock::now();
    for (std::size_t step_number = 1; step_number <= n_steps; ++step_number)
      {
        const double time_before = time_;
        step();
        max_balance_error = std::max(max_balance_error, energies_.relative_balance_error());
        const bool last = step_number == n_steps;
        if (step_number % history_every == 0 || last)
          history();
        if (step_number % field_every == 0 || last || model_.output.reaches_field_time(time_before, time_))
          write_fields();
        if (progress && step_number % 64 == 0)
          progress->update(step_number, time_, balance_text());
      }
    if (progress)
      progress->finish(n_steps, time_, balance_text());
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const EnergyBalance &e = energies_;
    summary["analysis"] = "dynamic";
    summary["n_steps"] = n_steps;
    summary["time_step_used"] = dt_;
    summary["energies"] = {{"kinetic", e.kinetic},
                           {"strain", e.strain},
                           {"external_work", e.external_work},
                           {"dissipated", e.dissipated},
                           {"peak_strain", e.peak_strain},
                           {"plastic_work", 0.0},
                           {"fracture_energy", 0.0},
                           {"balance_error_final", e.relative_balance_error()},
                           {"balance_error_max", max_balance_error}};
    summary["broken_bonds"] = 0;
    summary["max_contact_overlap"] = 0.0;
    summary["sphere_steps_per_second"] = seconds > 0 ? n_steps * n_spheres / seconds : 0.0;
    nlohmann::json probes, reaction_json;
    for (const NamedSet &p : probes_)
      probes[p.name] = vector_json(mean_displacement(p));
    for (const NamedSet &r : reactions_)
      reaction_json[r.name] = vector_json(reaction(r));
    summary["probes"] = probes;
    summary["reactions"] = reaction_json;
    double max_u[3] = {0, 0, 0}, global_max[3];
    for (int c = 0; c < 3; ++c)
      for (std::size_t s : owned_)
        max_u[c] = std::max(max_u[c], std::abs(u_.component(c)[s]));
    MPI_Allreduce(max_u, global_max, 3, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
    summary["max_abs_displacement"] = vector_json({{global_max[0], global_max[1], global_max[2]}});
    folder.message("dynamic analysis done: " + balance_text() + format(", max balance error %.2e", max_balance_error));
  }
} // namespace dsem
