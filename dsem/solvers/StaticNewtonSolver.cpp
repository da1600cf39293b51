#include "dsem/solvers/StaticNewtonSolver.h"

#include "dsem/base/RunFailure.h"
#include "dsem/base/SingleOpenMpThread.h"
#include "dsem/bonds/TangentStiffness.h"

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCholesky>
#include <unsupported/Eigen/IterativeSolvers>

#include <functional>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace dsem
{
  StaticNewtonSolver::StaticNewtonSolver(DsemSystem &system)
    : system_(system), committed_(system.initial_state()), trial_(committed_)
  {
    free_index_.assign(system.n_dofs(), -1);
    for (std::size_t dof = 0; dof < system.n_dofs(); ++dof)
      if (!system.is_constrained(dof))
        free_index_[dof] = static_cast<long>(n_free_++);
  }

  double StaticNewtonSolver::residual(double t, const VectorField &u, std::vector<double> &r_free, double &scale)
  {
    const std::size_t n = system_.n_spheres();
    VectorField f_int(n), f_ext(n);
    last_ = system_.internal_forces(u, f_int, committed_, trial_, nullptr, true);
    // A load step's trial stress overshoots far: its dissipation is the lattice stress after the
    // return times the plastic strain increment (backward Euler), not the energy released at u.
    last_.plastic_work = last_.plastic_work_at_final_stress;
    trial_.plastic_work = committed_.plastic_work + last_.plastic_work;
    system_.external_force(t, f_ext);
    r_free.assign(n_free_, 0.0);
    double norm = 0, applied = 0, supports = 0;
    for (int d = 0; d < 3; ++d)
      for (std::size_t s = 0; s < n; ++s)
        {
          const double F = f_int.component(d)[s] + f_ext.component(d)[s];
          const double fe = f_ext.component(d)[s];
          const long i = free_index_[3 * s + d];
          applied += fe * fe;
          if (i >= 0)
            {
              r_free[i] = F;
              norm += F * F;
            }
          else
            supports += F * F;
        }
    scale = std::max(std::sqrt(applied), std::sqrt(supports));
    return std::sqrt(norm);
  }

  StaticNewtonSolver::Report StaticNewtonSolver::solve(double t, VectorField &u)
  {
    const DsemSettings &settings = system_.settings();
    system_.apply_displacement_constraints(t, u);
    Report report;
    std::vector<double> r;
    report.residual = residual(t, u, r, report.force_scale);
    report.history.push_back(report.residual);

    Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>> cholesky;
    // A tangent that is not positive definite is diagnosed below (or the load step is cut back),
    // so CHOLMOD's own warning on stderr would only be noise.
    cholesky.cholmod().print = 0;
    // j2 has no exact lattice tangent: Newton-Krylov with the elastic tangent as preconditioner.
    const bool newton_krylov = system_.model().material.plasticity == PlasticityModel::j2;
    bool analysed = false;
    long analysed_non_zeros = 0;
    auto converged = [&]() {
      return report.residual <= settings.static_tolerance * report.force_scale || report.residual == 0.0;
    };
    auto finish = [&]() {
      report.plastic_work = last_.plastic_work;
      report.strain_energy = last_.strain_energy;
      std::swap(committed_, trial_);
      trial_ = committed_;
      return report;
    };
    // Extreme stiffness contrasts put the round-off floor of the residual above a strict
    // tolerance: three iterations without a 10% decrease, far below the force scale, end the solve
    // there (reported), instead of failing.
    auto at_round_off_floor = [&]() {
      const std::size_t n = report.history.size();
      return n >= 4 && report.residual < 1e-6 * report.force_scale &&
             report.history[n - 1] > 0.9 * report.history[n - 4];
    };
    for (unsigned int it = 0; it < settings.max_newton_iterations; ++it)
      {
        if (converged())
          return finish();
        if (at_round_off_floor())
          {
            report.round_off_limited = true;
            return finish();
          }

        // Free-free block of the tangent. Contacts and yielding may change the pattern, so it is
        // analysed again whenever its size changes.
        const Eigen::SparseMatrix<double> K = system_.tangent(u, committed_, trial_);
        std::vector<Eigen::Triplet<double>> entries;
        entries.reserve(K.nonZeros());
        for (int col = 0; col < K.outerSize(); ++col)
          for (Eigen::SparseMatrix<double>::InnerIterator e(K, col); e; ++e)
            {
              const long i = free_index_[e.row()], j = free_index_[e.col()];
              if (i >= 0 && j >= 0)
                entries.emplace_back(i, j, e.value());
            }
        Eigen::SparseMatrix<double> Kff(n_free_, n_free_);
        Kff.setFromTriplets(entries.begin(), entries.end());
        {
          const SingleOpenMpThread serial; // CHOLMOD: see SingleOpenMpThread
          if (!analysed || Kff.nonZeros() != analysed_non_zeros)
            {
              cholesky.analyzePattern(Kff);
              analysed = true;
              analysed_non_zeros = Kff.nonZeros();
            }
          cholesky.factorize(Kff);
        }
        if (cholesky.info() != Eigen::Success)
          {
            // Tell a singular system (unrestrained body) from an indefinite one (unstable model).
            Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(Kff);
            std::ostringstream why;
            why << "static Newton solve at load time " << t << ", iteration " << it + 1 << ": the tangent stiffness ";
            if (ldlt.info() == Eigen::Success)
              {
                const Eigen::VectorXd D = ldlt.vectorD();
                const double largest = D.cwiseAbs().maxCoeff();
                long n_negative = 0, n_zero = 0;
                for (long i = 0; i < D.size(); ++i)
                  {
                    if (std::abs(D[i]) <= 1e-12 * largest)
                      ++n_zero;
                    else if (D[i] < 0)
                      ++n_negative;
                  }
                if (n_zero > 0)
                  why << "is singular (" << n_zero << " zero pivots): the body is not restrained against rigid-body "
                      << "motion or has a mechanism; add constraints";
                else
                  why << "is not positive definite (" << n_negative << " negative pivots): the model is unstable "
                      << "(e.g. classic springs at nu > 1/4) or the load is beyond the limit load";
              }
            else
              why << "is singular: the body is not restrained against rigid-body motion; add constraints";
            throw RunFailure(why.str());
          }
        const Eigen::Map<const Eigen::VectorXd> rhs(r.data(), static_cast<long>(r.size()));
        Eigen::VectorXd du;
        {
          const SingleOpenMpThread serial;
          du = cholesky.solve(rhs);
        }
        if (newton_krylov)
          du = krylov_step(t, u, rhs, cholesky, du);

        // Line search on the potential along du (Crisfield's secant form): with net force r(u) =
        // -grad(potential), g(a) = du . r(u + a du) vanishes at the minimum along du. The full
        // step is kept unless it overshoots clearly; the residual norm is no merit function here
        // (it grows on the way to the solution of geometrically nonlinear problems).
        const VectorField start = u;
        auto move_to = [&](double step) {
          u = start;
          for (std::size_t dof = 0; dof < system_.n_dofs(); ++dof)
            if (free_index_[dof] >= 0)
              u.component(dof % 3)[dof / 3] += step * du[free_index_[dof]];
        };
        const double g0 = rhs.dot(du);
        move_to(1.0);
        if (settings.line_search && g0 > 0)
          {
            double step = 1.0, scale = 0;
            std::vector<double> r_trial;
            for (int trial = 0; trial < 5; ++trial)
              {
                residual(t, u, r_trial, scale);
                const double g = Eigen::Map<const Eigen::VectorXd>(r_trial.data(), static_cast<long>(r_trial.size())).dot(du);
                if (std::abs(g) <= 0.8 * g0)
                  break;
                // Secant estimate of the zero of g between 0 and the current step.
                const double next = std::clamp(step * g0 / (g0 - g), 0.1 * step, 2.0 * step);
                if (!std::isfinite(next) || next == step)
                  break;
                step = next;
                move_to(step);
              }
          }
        report.residual = residual(t, u, r, report.force_scale);
        report.history.push_back(report.residual);
        report.iterations = it + 1;
        if (!std::isfinite(report.residual))
          throw RunFailure("static Newton solve at load time " + std::to_string(t) + ": non-finite residual");
      }
    if (converged() || at_round_off_floor())
      {
        report.round_off_limited = !converged();
        return finish();
      }
    std::ostringstream why;
    why << "static Newton solve at load time " << t << " did not converge in " << settings.max_newton_iterations
        << " iterations: residual " << report.residual << " vs tolerance "
        << settings.static_tolerance * report.force_scale << "; use more load steps or raise DSEM/Static solver/max iterations";
    throw RunFailure(why.str());
  }

  namespace
  {
    // The Jacobian of the residual applied to a vector by a finite difference of residuals; the
    // shape Eigen's GMRES needs (rows() and a product with a vector).
    struct FiniteDifferenceJacobian
    {
      std::function<Eigen::VectorXd(const Eigen::VectorXd &)> apply;
      Eigen::Index n;
      Eigen::Index rows() const { return n; }
      Eigen::Index cols() const { return n; }
      Eigen::VectorXd operator*(const Eigen::VectorXd &v) const { return apply(v); }
    };

    struct CholeskyPreconditioner
    {
      const Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>> &cholesky;
      Eigen::VectorXd solve(const Eigen::VectorXd &b) const
      {
        const SingleOpenMpThread serial;
        return cholesky.solve(b);
      }
    };
  } // namespace

  Eigen::VectorXd StaticNewtonSolver::krylov_step(double t, const VectorField &u, const Eigen::VectorXd &r,
                                                  const Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>> &cholesky,
                                                  const Eigen::VectorXd &guess)
  {
    // J v = -(r(u + h v) - r(u)) / h with J = -dr/du (the tangent), perturbation of a small
    // fraction of the displacement scale (at least 1e-6 lattice spacings).
    double u_scale = 1e-6 * system_.lattice().spacing();
    for (int d = 0; d < 3; ++d)
      for (double v : u.component(d))
        u_scale = std::max(u_scale, std::abs(v));
    std::vector<double> r_perturbed;
    VectorField perturbed = u;
    double scale = 0;
    FiniteDifferenceJacobian J{[&](const Eigen::VectorXd &v) -> Eigen::VectorXd {
                                 const double v_max = v.cwiseAbs().maxCoeff();
                                 if (v_max == 0.0)
                                   return Eigen::VectorXd::Zero(v.size());
                                 const double h = 1e-7 * u_scale / v_max;
                                 perturbed = u;
                                 for (std::size_t dof = 0; dof < system_.n_dofs(); ++dof)
                                   if (free_index_[dof] >= 0)
                                     perturbed.component(dof % 3)[dof / 3] += h * v[free_index_[dof]];
                                 residual(t, perturbed, r_perturbed, scale);
                                 const Eigen::Map<const Eigen::VectorXd> rp(r_perturbed.data(), v.size());
                                 return -(rp - r) / h;
                               },
                               r.size()};
    Eigen::VectorXd du = guess;
    Eigen::Index iterations = 200;
    double tolerance = 1e-6;
    Eigen::internal::gmres(J, r, du, CholeskyPreconditioner{cholesky}, iterations, Eigen::Index(60), tolerance);
    return du;
  }

  void StaticNewtonSolver::internal_force(const VectorField &u, VectorField &f) const
  {
    LatticeState scratch = committed_;
    system_.internal_forces(u, f, committed_, scratch);
  }

  std::vector<std::pair<std::size_t, int>> StaticNewtonSolver::fracture_candidates(const VectorField &u) const
  {
    std::vector<std::pair<std::size_t, int>> candidates;
    if (!system_.settings().fracture())
      return candidates;
    LatticeState scratch = committed_;
    VectorField f(system_.n_spheres());
    system_.internal_forces(u, f, committed_, scratch, &candidates);
    return candidates;
  }

  std::array<double, 3> StaticNewtonSolver::reaction(double t, const VectorField &u,
                                                     const std::vector<std::size_t> &spheres) const
  {
    const std::size_t n = system_.n_spheres();
    VectorField f_int(n), f_ext(n);
    internal_force(u, f_int);
    system_.external_force(t, f_ext);
    std::array<double, 3> r{{0, 0, 0}};
    for (std::size_t s : spheres)
      for (int d = 0; d < 3; ++d)
        if (system_.is_constrained(3 * s + d))
          r[d] -= f_int.component(d)[s] + f_ext.component(d)[s];
    return r;
  }
} // namespace dsem
