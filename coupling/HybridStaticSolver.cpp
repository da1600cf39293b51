#include "coupling/HybridStaticSolver.h"

#include "dsem/base/InputError.h"
#include "dsem/base/RunFailure.h"
#include "dsem/base/SingleOpenMpThread.h"

#include <deal.II/base/mpi.h>
#include <deal.II/lac/affine_constraints.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace coupling
{
  namespace
  {
    double norm2(const std::vector<double> &v)
    {
      double s = 0;
      for (double x : v)
        s += x * x;
      return std::sqrt(s);
    }
  } // namespace

  HybridStaticSolver::HybridStaticSolver(HybridProblem &problem, Lattice lattice)
    : problem_(problem), lattice_(lattice)
  {
    build_reduced_system();
  }

  HybridStaticSolver::~HybridStaticSolver() = default;

  void HybridStaticSolver::build_reduced_system()
  {
    fem::SolidMechanicsProblem &fem = problem_.fem();
    const MPI_Comm comm = problem_.communicator();
    const bool root = problem_.is_root();

    // FE stiffness (weighted, unconstrained) and the supported DoFs, gathered on root.
    const Eigen::SparseMatrix<double> K_fem = problem_.fem_stiffness();
    const std::vector<HybridProblem::GlobalDof> supported = problem_.supported_dofs();

    long counts[3] = {0, 0, 0};
    if (root)
      {
        const std::size_t n_fem = fem.n_dofs();
        const dsem::DsemSystem &dsem = problem_.dsem();
        std::vector<Eigen::Triplet<double>> t;
        std::vector<double> diagonal(n_fem, 0.0);
        double largest = 0;
        for (std::size_t i = 0; i < n_fem; ++i)
          diagonal[i] = K_fem.coeff(i, i), largest = std::max(largest, std::abs(diagonal[i]));

        std::vector<std::uint8_t> is_supported(n_fem, 0);
        for (const auto d : supported)
          is_supported[d] = 1;
        // Unknowns: free FE DoFs with stiffness (cells outside the core touch them), then free
        // lattice DoFs. DoFs only core cells touch have an exactly zero row (w_F = 0 there).
        fem_unknown_.assign(n_fem, -1);
        long n = 0;
        for (std::size_t i = 0; i < n_fem; ++i)
          {
            if (std::abs(diagonal[i]) <= 1e-14 * largest)
              {
                ++n_inactive_;
                continue;
              }
            if (!is_supported[i])
              fem_unknown_[i] = n++;
          }
        n_fem_unknowns_ = static_cast<std::size_t>(n);
        const std::size_t n_dsem = dsem.n_dofs();
        dsem_unknown_.assign(n_dsem, -1);
        for (std::size_t dof = 0; dof < n_dsem; ++dof)
          if (problem_.tie_number(dof / 3) < 0 && !dsem.is_constrained(dof))
            dsem_unknown_[dof] = n++;
        n_unknowns_ = static_cast<std::size_t>(n);

        // P maps the unknowns to all DoFs (FE first, then the lattice); tied rows are G.
        std::vector<Eigen::Triplet<double>> p;
        for (std::size_t i = 0; i < n_fem; ++i)
          if (fem_unknown_[i] >= 0)
            p.emplace_back(i, fem_unknown_[i], 1.0);
        for (std::size_t dof = 0; dof < n_dsem; ++dof)
          {
            if (dsem_unknown_[dof] >= 0)
              p.emplace_back(n_fem + dof, dsem_unknown_[dof], 1.0);
            const long k = problem_.tie_number(dof / 3);
            if (k >= 0)
              for (const auto &e : problem_.tie_rows()[3 * k + dof % 3])
                if (fem_unknown_[e.dof] >= 0)
                  p.emplace_back(n_fem + dof, fem_unknown_[e.dof], e.value);
          }
        P_.resize(n_fem + n_dsem, n_unknowns_);
        P_.setFromTriplets(p.begin(), p.end());

        committed_ = dsem.initial_state();
        trial_ = committed_;
        dsem_tangent_ = dsem.tangent(dsem::VectorField(dsem.n_spheres()), committed_, committed_);
        factorize(K_fem);
        counts[0] = cholesky_->info() == Eigen::Success ? 1 : 0;
        counts[1] = static_cast<long>(n_unknowns_);
        counts[2] = static_cast<long>(n_fem_unknowns_);
      }
    MPI_Bcast(counts, 3, MPI_LONG, 0, comm);
    if (!counts[0])
      throw dsem::RunFailure("hybrid static solve: the coupled stiffness is not positive definite (supports that "
                             "do not remove every rigid motion, or a zero-energy mode where a weight vanishes)");
    n_unknowns_ = static_cast<std::size_t>(counts[1]);
    n_fem_unknowns_ = static_cast<std::size_t>(counts[2]);
    fem_plastic_ = fem.is_plastic();
    dsem_plastic_ = problem_.dsem().has_plasticity();
    if (dsem_plastic_ && lattice_ == Lattice::linearised)
      throw dsem::InputError("Coupling/lattice kinematics", "linearised",
                             "nonlinear with plasticity (the linearised lattice is elastic)");
  }

  bool HybridStaticSolver::factorize(const Eigen::SparseMatrix<double> &K_fem)
  {
    const std::size_t n_fem = static_cast<std::size_t>(K_fem.rows());
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(K_fem.nonZeros() + dsem_tangent_.nonZeros());
    for (int k = 0; k < K_fem.outerSize(); ++k)
      for (Eigen::SparseMatrix<double>::InnerIterator it(K_fem, k); it; ++it)
        t.emplace_back(it.row(), it.col(), it.value());
    for (int k = 0; k < dsem_tangent_.outerSize(); ++k)
      for (Eigen::SparseMatrix<double>::InnerIterator it(dsem_tangent_, k); it; ++it)
        t.emplace_back(n_fem + it.row(), n_fem + it.col(), it.value());
    const auto n_all = static_cast<Eigen::Index>(n_fem + dsem_tangent_.rows());
    Eigen::SparseMatrix<double> K_all(n_all, n_all);
    K_all.setFromTriplets(t.begin(), t.end());
    const Eigen::SparseMatrix<double> K_reduced = P_.transpose() * (K_all * P_);
    const dsem::SingleOpenMpThread serial; // CHOLMOD: see SingleOpenMpThread
    if (!cholesky_)
      {
        cholesky_ = std::make_unique<Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>>>();
        cholesky_->analyzePattern(K_reduced);
      }
    cholesky_->factorize(K_reduced);
    return cholesky_->info() == Eigen::Success;
  }

  HybridStaticSolver::Residual HybridStaticSolver::residual(double t)
  {
    fem::SolidMechanicsProblem &fem = problem_.fem();
    const bool root = problem_.is_root();
    Residual result;

    fem::SolidMechanicsProblem::VectorType u = fem.solution();
    fem.apply_prescribed_values(t, u);
    fem.set_solution(u);
    fem::SolidMechanicsProblem::VectorType f_int, f_ext;
    fem.compute_internal_force(fem.ghosted_solution(), f_int);
    fem.external_force(t, f_ext);
    const std::vector<double> u_fem = problem_.gather(fem.solution());
    const std::vector<double> fi_fem = problem_.gather(f_int);
    const std::vector<double> fe_fem = problem_.gather(f_ext);

    double norms[3] = {0, 0, 0};
    if (root)
      {
        const dsem::DsemSystem &dsem = problem_.dsem();
        dsem::VectorField &u_dsem = problem_.dsem_displacement();
        dsem.apply_displacement_constraints(t, u_dsem);
        problem_.tie_spheres(u_fem, u_dsem);
        const std::size_t n_s = dsem.n_spheres();
        // Force the lattice exerts on the spheres, f = -dW/du.
        std::vector<double> f_dsem(3 * n_s, 0.0);
        if (lattice_ == Lattice::linearised)
          {
            Eigen::VectorXd x(3 * n_s);
            for (std::size_t s = 0; s < n_s; ++s)
              for (int c = 0; c < 3; ++c)
                x[3 * s + c] = u_dsem.component(c)[s];
            const Eigen::VectorXd f = -(dsem_tangent_ * x);
            for (std::size_t i = 0; i < 3 * n_s; ++i)
              f_dsem[i] = f[i];
          }
        else
          {
            dsem::VectorField f(n_s);
            dsem.internal_forces(u_dsem, f, committed_, trial_);
            for (std::size_t s = 0; s < n_s; ++s)
              for (int c = 0; c < 3; ++c)
                f_dsem[3 * s + c] = f.component(c)[s];
          }
        dsem::VectorField load(n_s);
        problem_.dsem_external_force(t, load);

        // Resistance minus load on every DoF; tied rows carried to the FE DoFs by G^T.
        const std::size_t n_fem = u_fem.size();
        result.dsem_full.assign(3 * n_s, 0.0);
        std::vector<double> int_fem = fi_fem, ext_fem = fe_fem, int_dsem(3 * n_s), ext_dsem(3 * n_s);
        for (std::size_t s = 0; s < n_s; ++s)
          for (int c = 0; c < 3; ++c)
            {
              const std::size_t dof = 3 * s + c;
              int_dsem[dof] = -f_dsem[dof];
              ext_dsem[dof] = load.component(c)[s];
              result.dsem_full[dof] = int_dsem[dof] - ext_dsem[dof];
              const long k = problem_.tie_number(s);
              if (k >= 0)
                for (const auto &e : problem_.tie_rows()[3 * k + c])
                  {
                    int_fem[e.dof] += e.value * int_dsem[dof];
                    ext_fem[e.dof] += e.value * ext_dsem[dof];
                  }
            }
        result.fem_full.resize(n_fem);
        for (std::size_t i = 0; i < n_fem; ++i)
          result.fem_full[i] = int_fem[i] - ext_fem[i];
        result.reduced.assign(n_unknowns_, 0.0);
        for (std::size_t i = 0; i < n_fem; ++i)
          if (fem_unknown_[i] >= 0)
            result.reduced[fem_unknown_[i]] = result.fem_full[i];
        // Force scale over the DoFs that carry forces: FE DoFs (reactions included) and free spheres.
        double ext2 = 0, int2 = 0;
        for (std::size_t i = 0; i < n_fem; ++i)
          ext2 += ext_fem[i] * ext_fem[i], int2 += int_fem[i] * int_fem[i];
        for (std::size_t dof = 0; dof < 3 * n_s; ++dof)
          if (problem_.tie_number(dof / 3) < 0)
            {
              ext2 += ext_dsem[dof] * ext_dsem[dof], int2 += int_dsem[dof] * int_dsem[dof];
              if (dsem_unknown_[dof] >= 0)
                result.reduced[dsem_unknown_[dof]] = result.dsem_full[dof];
            }
        norms[0] = norm2(result.reduced);
        for (double g : result.reduced)
          norms[1] = std::max(norms[1], std::abs(g));
        norms[2] = std::max(std::sqrt(ext2), std::sqrt(int2));
      }
    MPI_Bcast(norms, 3, MPI_DOUBLE, 0, problem_.communicator());
    result.norm = norms[0];
    result.max_entry = norms[1];
    result.force_scale = norms[2];
    return result;
  }

  HybridStaticSolver::Report HybridStaticSolver::solve(double t)
  {
    fem::SolidMechanicsProblem &fem = problem_.fem();
    const bool root = problem_.is_root();
    const CouplingSettings &settings = problem_.settings();
    Report report;
    Residual r = residual(t);
    auto relative = [](const Residual &r) { return r.norm / std::max(r.force_scale, 1e-300); };
    report.history.push_back(relative(r));
    while (!(r.norm <= settings.tolerance * r.force_scale))
      {
        if (report.iterations >= settings.max_iterations)
          {
            std::ostringstream s;
            s << "hybrid static solve at t = " << t << " did not converge in " << report.iterations
              << " iterations: relative residual " << relative(r) << " > tolerance " << settings.tolerance
              << " (large lattice deformation with the reference tangent; use smaller load steps)";
            throw dsem::RunFailure(s.str());
          }
        if (fem_plastic_)
          {
            // The FE's consistent tangent at the current state (return mapping from the committed
            // history), unconstrained: the supports are eliminated by P.
            dealii::AffineConstraints<double> none;
            none.reinit(fem.locally_relevant_dofs());
            none.close();
            fem::SolidMechanicsProblem::VectorType f_ext, f_int;
            fem.external_force(t, f_ext);
            fem.assemble_system(fem.ghosted_solution(), f_ext, none, f_int);
            const Eigen::SparseMatrix<double> K = problem_.gather_matrix(fem.system_matrix());
            long ok = root ? (factorize(K) ? 1 : 0) : 1;
            MPI_Bcast(&ok, 1, MPI_LONG, 0, problem_.communicator());
            if (!ok)
              throw dsem::RunFailure("hybrid static solve at t = " + std::to_string(t) +
                                     ": the coupled tangent is not positive definite (plastic collapse?)");
          }
        std::vector<double> u_fem = problem_.gather(fem.solution());
        if (root)
          {
            Eigen::VectorXd g(n_unknowns_);
            for (std::size_t i = 0; i < n_unknowns_; ++i)
              g[i] = r.reduced[i];
            Eigen::VectorXd dq;
            {
              const dsem::SingleOpenMpThread serial;
              dq = cholesky_->solve(-g);
            }
            for (std::size_t i = 0; i < u_fem.size(); ++i)
              if (fem_unknown_[i] >= 0)
                u_fem[i] += dq[fem_unknown_[i]];
            dsem::VectorField &u_dsem = problem_.dsem_displacement();
            for (std::size_t dof = 0; dof < dsem_unknown_.size(); ++dof)
              if (dsem_unknown_[dof] >= 0)
                u_dsem.component(dof % 3)[dof / 3] += dq[dsem_unknown_[dof]];
          }
        fem::SolidMechanicsProblem::VectorType u = fem.solution();
        problem_.scatter(u_fem, u);
        fem.set_solution(u);
        ++report.iterations;
        r = residual(t);
        report.history.push_back(relative(r));
      }
    report.converged = true;
    report.residual = relative(r);
    report.force_scale = r.force_scale;
    // The FE residual over all DoFs: its supported entries are the reactions.
    fem::SolidMechanicsProblem::VectorType residual_vector = fem.solution();
    problem_.scatter(r.fem_full, residual_vector);
    fem.set_residual(residual_vector);
    fem.set_time(t);
    if (fem_plastic_)
      fem.commit_history();
    if (root && dsem_plastic_)
      committed_ = trial_;
    lattice_residual_ = r.dsem_full;
    return report;
  }

  void HybridStaticSolver::restore(const dsem::LatticeState &committed, const std::vector<double> &lattice_residual)
  {
    committed_ = committed;
    trial_ = committed;
    lattice_residual_ = lattice_residual;
  }

  std::array<double, 3> HybridStaticSolver::lattice_reaction(const std::vector<std::size_t> &spheres) const
  {
    std::array<double, 3> f{{0, 0, 0}};
    if (lattice_residual_.empty())
      return f;
    const dsem::DsemSystem &dsem = problem_.dsem();
    for (const std::size_t s : spheres)
      if (problem_.tie_number(s) < 0)
        for (int c = 0; c < 3; ++c)
          if (dsem.is_constrained(3 * s + c))
            f[c] += lattice_residual_[3 * s + c];
    return f;
  }
} // namespace coupling
