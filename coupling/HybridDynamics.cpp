#include "coupling/HybridDynamics.h"

#include "dsem/base/InputError.h"
#include "dsem/base/SingleOpenMpThread.h"

#include <deal.II/base/mpi.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace coupling
{
  namespace
  {
    // max_i sum_j |K_ij| / m_i over the rows with mass (K symmetric: column sums).
    double gershgorin_omega_squared(const Eigen::SparseMatrix<double> &K, const std::function<double(Eigen::Index)> &mass)
    {
      double worst = 0;
      for (Eigen::Index k = 0; k < K.outerSize(); ++k)
        {
          const double m = mass(k);
          if (!(m > 0))
            continue;
          double sum = 0;
          for (Eigen::SparseMatrix<double>::InnerIterator it(K, k); it; ++it)
            sum += std::abs(it.value());
          worst = std::max(worst, sum / m);
        }
      return worst;
    }
  } // namespace

  HybridDynamics::HybridDynamics(HybridProblem &problem, bool linearised_lattice, unsigned int subcycles, double safety)
    : problem_(problem), linearised_(linearised_lattice), subcycles_(std::max(1u, subcycles))
  {
    fem::SolidMechanicsProblem &fem = problem_.fem();
    K_fem_ = problem_.fem_stiffness();
    m_fem_ = problem_.gather(fem.lumped_mass());
    const std::vector<HybridProblem::GlobalDof> supported = problem_.supported_dofs();
    fem_points_ = problem_.fem_support_points();
    double steps[2] = {0, 0};
    if (problem_.is_root())
      {
        const std::size_t n = m_fem_.size();
        const double largest = *std::max_element(m_fem_.begin(), m_fem_.end());
        fem_active_.assign(n, 0);
        for (std::size_t i = 0; i < n; ++i)
          fem_active_[i] = m_fem_[i] > 1e-14 * largest;
        std::vector<std::uint8_t> is_supported(n, 0);
        for (const auto d : supported)
          is_supported[d] = 1;
        fem_free_.assign(n, -1);
        long n_free = 0;
        for (std::size_t i = 0; i < n; ++i)
          if (fem_active_[i] && !is_supported[i])
            fem_free_[i] = n_free++;

        const dsem::DsemSystem &dsem = problem_.dsem();
        m_dsem_.resize(dsem.n_spheres());
        for (std::size_t s = 0; s < dsem.n_spheres(); ++s)
          m_dsem_[s] = dsem.mass()[s] * problem_.sphere_weights()[s];
        const dsem::LatticeState state = dsem.initial_state();
        K_dsem_ = dsem.tangent(dsem::VectorField(dsem.n_spheres()), state, state);

        const double omega_fem2 =
          gershgorin_omega_squared(K_fem_, [&](Eigen::Index i) { return fem_active_[i] ? m_fem_[i] : 0.0; });
        const double omega_dsem2 = gershgorin_omega_squared(K_dsem_, [&](Eigen::Index i) { return m_dsem_[i / 3]; });
        steps[0] = 2 / std::sqrt(omega_fem2);
        steps[1] = 2 / std::sqrt(omega_dsem2);

        // The tied FE DoFs: free FE DoFs in some tie row.
        const auto &tied = problem_.tied_spheres();
        std::vector<Eigen::Triplet<double>> t;
        is_tied_fem_.assign(n, 0);
        for (std::size_t row = 0; row < 3 * tied.size(); ++row)
          for (const auto &e : problem_.tie_rows()[row])
            if (fem_free_[e.dof] >= 0 && !is_tied_fem_[e.dof])
              is_tied_fem_[e.dof] = 1, tied_fem_dofs_.push_back(e.dof);
        // A = G M_F^-1 G^T + M_D^-1 is as large as the band's spheres and much denser (every pair of
        // spheres around a common FE node couples); by the Woodbury identity
        // A^-1 = M_D - M_D G B^-1 G^T M_D with B = M_F + G^T M_D G over the tied FE DoFs only,
        // which is small. Exact, not a lumping.
        std::vector<long> compact(n, -1);
        for (std::size_t j = 0; j < tied_fem_dofs_.size(); ++j)
          compact[tied_fem_dofs_[j]] = static_cast<long>(j);
        t.clear();
        for (std::size_t row = 0; row < 3 * tied.size(); ++row)
          for (const auto &e : problem_.tie_rows()[row])
            if (fem_free_[e.dof] >= 0)
              t.emplace_back(row, compact[e.dof], e.value);
        G_tied_.resize(3 * tied.size(), tied_fem_dofs_.size());
        G_tied_.setFromTriplets(t.begin(), t.end());
        m_tied_.resize(3 * tied.size());
        for (std::size_t k = 0; k < tied.size(); ++k)
          for (int c = 0; c < 3; ++c)
            m_tied_[3 * k + c] = m_dsem_[tied[k]];
        Eigen::SparseMatrix<double> B = G_tied_.transpose() * m_tied_.asDiagonal() * G_tied_;
        for (std::size_t j = 0; j < tied_fem_dofs_.size(); ++j)
          B.coeffRef(j, j) += m_fem_[tied_fem_dofs_[j]];
        B_ = std::make_unique<Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>>>();
        {
          const dsem::SingleOpenMpThread serial; // CHOLMOD: see SingleOpenMpThread
          B_->compute(B);
        }

        u_fem_.assign(n, 0.0);
        v_fem_.assign(n, 0.0);
        problem_.dsem_displacement().fill(0.0);
        v_dsem_.resize(dsem.n_spheres());
      }
    MPI_Bcast(steps, 2, MPI_DOUBLE, 0, problem_.communicator());
    fem_stable_ = steps[0];
    dsem_stable_ = steps[1];
    dt_fem_ = safety * dsem_stable_ * subcycles_;
    if (dt_fem_ > safety * fem_stable_)
      {
        std::ostringstream allowed;
        allowed << "1 ... " << std::max(1, int(std::floor(fem_stable_ / dsem_stable_)))
                << " (the FE step m dt_D must stay below the FE stability limit " << fem_stable_
                << " s; the lattice step is " << safety * dsem_stable_ << " s)";
        throw dsem::InputError("Coupling/subcycles", std::to_string(subcycles_), allowed.str());
      }
  }

  HybridDynamics::~HybridDynamics() = default;

  void HybridDynamics::set_initial_state(const std::vector<double> &u_fem, const std::vector<double> &v_fem,
                                         const dsem::VectorField &u_dsem, const dsem::VectorField &v_dsem)
  {
    u_fem_ = u_fem;
    v_fem_ = v_fem;
    problem_.dsem_displacement() = u_dsem;
    v_dsem_ = v_dsem;
    problem_.tie_spheres(u_fem_, problem_.dsem_displacement());
    problem_.tie_spheres(v_fem_, v_dsem_);
    started_ = false;
  }

  double HybridDynamics::lattice_force(const dsem::VectorField &u, std::vector<double> &f) const
  {
    const std::size_t n = u.size();
    f.assign(3 * n, 0.0);
    if (linearised_)
      {
        Eigen::VectorXd x(3 * n);
        for (std::size_t s = 0; s < n; ++s)
          for (int c = 0; c < 3; ++c)
            x[3 * s + c] = u.component(c)[s];
        const Eigen::VectorXd Kx = K_dsem_ * x;
        for (std::size_t i = 0; i < 3 * n; ++i)
          f[i] = -Kx[i];
        return 0.5 * x.dot(Kx);
      }
    const dsem::DsemSystem &dsem = problem_.dsem();
    dsem::VectorField force(n);
    const dsem::LatticeState state = dsem.initial_state();
    dsem::LatticeState trial = state;
    const double W = dsem.internal_forces(u, force, state, trial).strain_energy;
    for (std::size_t s = 0; s < n; ++s)
      for (int c = 0; c < 3; ++c)
        f[3 * s + c] = force.component(c)[s];
    return W;
  }

  void HybridDynamics::advance()
  {
    // Distributed FE loads (weighted by w_F) at t_n: collective.
    std::vector<double> f_ext_fem;
    const bool fem_loads = !problem_.fem().external_loads().empty();
    if (fem_loads)
      {
        fem::SolidMechanicsProblem::VectorType f;
        problem_.fem().external_force(time_, f);
        f_ext_fem = problem_.gather(f);
      }
    if (!problem_.is_root())
      {
        time_ += dt_fem_;
        return;
      }
    const bool dsem_loads = problem_.dsem().has_loads();
    dsem::VectorField f_ext_dsem;
    const std::size_t n = u_fem_.size();
    const std::size_t n_s = m_dsem_.size();
    const double dt = dt_fem_, h = dt_fem_ / subcycles_;
    const dsem::DsemSystem &dsem = problem_.dsem();
    dsem::VectorField &u_dsem = problem_.dsem_displacement();
    const auto &tied = problem_.tied_spheres();
    const Eigen::Map<const Eigen::VectorXd> u_map(u_fem_.data(), n);

    Eigen::VectorXd Ku = K_fem_ * u_map;
    std::vector<double> f_lattice;
    if (!started_)
      {
        // Leapfrog start: v^{-1/2} = v^0 - dt/2 a^0 on each side.
        for (std::size_t i = 0; i < n; ++i)
          if (fem_free_[i] >= 0)
            v_fem_[i] -= 0.5 * dt * ((fem_loads ? f_ext_fem[i] : 0.0) - Ku[i]) / m_fem_[i];
        lattice_force(u_dsem, f_lattice);
        for (std::size_t s = 0; s < n_s; ++s)
          for (int c = 0; c < 3; ++c)
            v_dsem_.component(c)[s] -= 0.5 * h * f_lattice[3 * s + c] / m_dsem_[s];
        started_ = true;
      }

    // FE trial half-step velocity.
    std::vector<double> v_new(n, 0.0);
    for (std::size_t i = 0; i < n; ++i)
      if (fem_free_[i] >= 0)
        v_new[i] = v_fem_[i] + dt * ((fem_loads ? f_ext_fem[i] : 0.0) - Ku[i]) / m_fem_[i];

    // Lattice substeps. After each free lattice update the tied spheres' velocity is made equal to
    // G v_F by impulses on both sides (A lambda = g); the FE velocity is the one of its step, so its
    // corrections accumulate, and the FE displacement integrates the velocity of every substep, so
    // that u_D,tied = G u_F holds after every substep.
    dsem::VectorField v_before = v_dsem_, v_first;
    std::vector<double> v_fem_first;
    double step_work = 0;
    dsem_strain_.assign(3 * n_s, 0.0);
    std::vector<double> du_fem(n, 0.0);
    Eigen::VectorXd g(3 * tied.size());
    for (unsigned int step = 0; step < subcycles_; ++step)
      {
        lattice_force(u_dsem, f_lattice);
        if (step == 0)
          for (std::size_t s = 0; s < n_s; ++s)
            for (int c = 0; c < 3; ++c)
              dsem_strain_[3 * s + c] = -0.5 * u_dsem.component(c)[s] * f_lattice[3 * s + c];
        if (dsem_loads)
          {
            problem_.dsem_external_force(time_ + step * h, f_ext_dsem);
            for (std::size_t s = 0; s < n_s; ++s)
              for (int c = 0; c < 3; ++c)
                f_lattice[3 * s + c] += f_ext_dsem.component(c)[s];
          }
        for (std::size_t s = 0; s < n_s; ++s)
          for (int c = 0; c < 3; ++c)
            if (!dsem.is_constrained(3 * s + c) || problem_.tie_number(s) >= 0)
              v_dsem_.component(c)[s] += h * f_lattice[3 * s + c] / m_dsem_[s];
        for (std::size_t k = 0; k < tied.size(); ++k)
          for (int c = 0; c < 3; ++c)
            {
              const std::size_t row = 3 * k + c;
              double Gv = 0;
              for (const auto &e : problem_.tie_rows()[row])
                Gv += e.value * v_new[e.dof];
              g[row] = v_dsem_.component(c)[tied[k]] - Gv;
            }
        const Eigen::VectorXd Mg = m_tied_.cwiseProduct(g);
        Eigen::VectorXd y;
        {
          const dsem::SingleOpenMpThread serial;
          y = B_->solve(G_tied_.transpose() * Mg);
        }
        const Eigen::VectorXd lambda = Mg - m_tied_.cwiseProduct(G_tied_ * y);
        const Eigen::VectorXd fem_correction = G_tied_.transpose() * lambda;
        for (std::size_t j = 0; j < tied_fem_dofs_.size(); ++j)
          v_new[tied_fem_dofs_[j]] += fem_correction[j] / m_fem_[tied_fem_dofs_[j]];
        for (std::size_t k = 0; k < tied.size(); ++k)
          for (int c = 0; c < 3; ++c)
            v_dsem_.component(c)[tied[k]] -= lambda[3 * k + c] / m_dsem_[tied[k]];
        for (std::size_t s = 0; s < n_s; ++s)
          for (int c = 0; c < 3; ++c)
            {
              u_dsem.component(c)[s] += h * v_dsem_.component(c)[s];
              // Work of the load held over the substep.
              if (dsem_loads)
                step_work += f_ext_dsem.component(c)[s] * h * v_dsem_.component(c)[s];
            }
        // Only the DoFs the ties touch change velocity within the step; the rest move by dt v_F.
        for (const std::size_t i : tied_fem_dofs_)
          du_fem[i] += h * v_new[i];
        if (step == 0)
          v_first = v_dsem_, v_fem_first = v_new;
      }

    // Energies at t_n: velocities as the mean of the (sub)steps' velocities around it.
    fem_kinetic_.assign(n, 0.0);
    fem_strain_.assign(n, 0.0);
    energies_ = Energies{};
    for (std::size_t i = 0; i < n; ++i)
      {
        const double v = 0.5 * (v_fem_[i] + v_fem_first[i]);
        fem_kinetic_[i] = fem_active_[i] ? 0.5 * m_fem_[i] * v * v : 0.0;
        fem_strain_[i] = 0.5 * u_fem_[i] * Ku[i];
        energies_.kinetic_fem += fem_kinetic_[i];
        energies_.strain_fem += fem_strain_[i];
      }
    dsem_kinetic_.assign(3 * n_s, 0.0);
    for (std::size_t s = 0; s < n_s; ++s)
      for (int c = 0; c < 3; ++c)
        {
          const double v = 0.5 * (v_before.component(c)[s] + v_first.component(c)[s]);
          dsem_kinetic_[3 * s + c] = 0.5 * m_dsem_[s] * v * v;
          energies_.kinetic_dsem += dsem_kinetic_[3 * s + c];
          energies_.strain_dsem += dsem_strain_[3 * s + c];
        }
    energy_time_ = time_;
    energies_.external_work = external_work_; // the work up to t_n

    for (std::size_t i = 0; i < n; ++i)
      {
        const double du = is_tied_fem_[i] ? du_fem[i] : dt * v_new[i];
        if (fem_loads)
          step_work += f_ext_fem[i] * du;
        u_fem_[i] += du;
      }
    external_work_ += step_work;
    v_fem_ = std::move(v_new);
    time_ += dt;
  }

  HybridDynamics::State HybridDynamics::state() const
  {
    State s;
    s.time = time_, s.energy_time = energy_time_, s.external_work = external_work_, s.started = started_;
    s.u_fem = u_fem_, s.v_fem = v_fem_;
    s.u_dsem = problem_.dsem_displacement(), s.v_dsem = v_dsem_;
    s.fem_kinetic = fem_kinetic_, s.fem_strain = fem_strain_, s.dsem_kinetic = dsem_kinetic_, s.dsem_strain = dsem_strain_;
    s.energies = energies_;
    return s;
  }

  void HybridDynamics::restore(const State &s)
  {
    time_ = s.time, energy_time_ = s.energy_time, external_work_ = s.external_work, started_ = s.started;
    energies_ = s.energies;
    if (!problem_.is_root())
      return;
    u_fem_ = s.u_fem, v_fem_ = s.v_fem;
    problem_.dsem_displacement() = s.u_dsem, v_dsem_ = s.v_dsem;
    fem_kinetic_ = s.fem_kinetic, fem_strain_ = s.fem_strain, dsem_kinetic_ = s.dsem_kinetic, dsem_strain_ = s.dsem_strain;
  }

  double HybridDynamics::energy_in(const std::function<bool(const std::array<double, 3> &)> &inside) const
  {
    double e = 0;
    for (std::size_t i = 0; i < fem_kinetic_.size(); ++i)
      if (inside(fem_points_[i]))
        e += fem_kinetic_[i] + fem_strain_[i];
    const dsem::CubicLattice &lat = problem_.dsem().lattice();
    for (std::size_t s = 0; s < m_dsem_.size(); ++s)
      if (inside(lat.reference_position(s)))
        for (int c = 0; c < 3; ++c)
          e += dsem_kinetic_[3 * s + c] + dsem_strain_[3 * s + c];
    return e;
  }

  double HybridDynamics::constraint_violation() const
  {
    double worst = 0;
    const auto &tied = problem_.tied_spheres();
    for (std::size_t k = 0; k < tied.size(); ++k)
      for (int c = 0; c < 3; ++c)
        {
          double Gu = 0;
          for (const auto &e : problem_.tie_rows()[3 * k + c])
            Gu += e.value * u_fem_[e.dof];
          worst = std::max(worst, std::abs(problem_.dsem_displacement().component(c)[tied[k]] - Gu));
        }
    return worst;
  }

  void HybridDynamics::sync_fem_solution()
  {
    fem::SolidMechanicsProblem::VectorType u = problem_.fem().solution();
    problem_.scatter(u_fem_, u);
    problem_.fem().set_solution(u);
  }
} // namespace coupling
