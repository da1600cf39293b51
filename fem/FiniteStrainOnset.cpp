#include "fem/FiniteStrainOnset.h"

#include "dsem/base/InputError.h"
#include "dsem/base/RunFailure.h"

#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/fe/fe_values.h>

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCholesky>

#include <cmath>
#include <string>

namespace fem
{
  using namespace dealii;

  FiniteStrainOnset::FiniteStrainOnset(SolidMechanicsProblem &problem)
    : problem_(problem)
  {
    if (problem.is_plastic())
      throw dsem::InputError("Material/plasticity", "j2", "none for an elastic stability onset");
    const unsigned int n_ranks = Utilities::MPI::n_mpi_processes(problem.mpi_communicator());
    if (n_ranks != 1)
      throw dsem::InputError("MPI ranks", std::to_string(n_ranks), "1 (the finite-strain onset is serial)");
    const double e = problem.model().material.young_modulus, nu = problem.model().material.poisson_ratio;
    lambda_ = e * nu / ((1 + nu) * (1 - 2 * nu));
    mu_ = e / (2 * (1 + nu));
    if (!problem.external_loads().empty())
      throw dsem::InputError("Loads", problem.external_loads().front().name,
                             "none for the finite-strain onset (it follows prescribed displacements only)");
    constrained_.assign(problem.n_dofs(), false);
    for (const auto &d : problem.dirichlet_dofs())
      constrained_[d.dof] = true;
    u_.reinit(problem.n_dofs());
  }

  void FiniteStrainOnset::assemble(const Vector<double> &u, Vector<double> &internal_force,
                                   SparseMatrix *tangent) const
  {
    const FESystem<3> &fe = problem_.fe();
    const QGauss<3> quadrature(fe.degree + 1);
    FEValues<3> values(problem_.mapping(), fe, quadrature, update_gradients | update_JxW_values);
    const FEValuesExtractors::Vector displacement(0);
    const unsigned int n = fe.n_dofs_per_cell(), n_q = quadrature.size();
    std::vector<types::global_dof_index> dofs(n);
    std::vector<Tensor<2, 3>> grad_u(n_q);
    // FE_Q^3 is primitive: shape function i moves component c_i only, with the scalar gradient
    // g_i, so grad phi_i = e_{c_i} (x) g_i.
    std::vector<unsigned int> component(n);
    for (unsigned int i = 0; i < n; ++i)
      component[i] = fe.system_to_component_index(i).first;
    std::vector<Tensor<1, 3>> g(n), s_g(n);
    std::vector<SymmetricTensor<2, 3>> d_strain(n), d_stress(n);
    std::vector<Eigen::Triplet<double>> triplets;
    Vector<double> cell_force(n);
    FullMatrix<double> cell_matrix(n, n);
    internal_force.reinit(u.size());
    const SymmetricTensor<2, 3> identity = unit_symmetric_tensor<3>();
    auto stress_of = [&](const SymmetricTensor<2, 3> &e) { return lambda_ * trace(e) * identity + 2 * mu_ * e; };

    for (const auto &cell : problem_.dof_handler().active_cell_iterators())
      {
        values.reinit(cell);
        cell->get_dof_indices(dofs);
        values[displacement].get_function_gradients(u, grad_u);
        cell_force = 0;
        cell_matrix = 0;
        for (unsigned int q = 0; q < n_q; ++q)
          {
            Tensor<2, 3> f = grad_u[q];
            for (unsigned int d = 0; d < 3; ++d)
              f[d][d] += 1;
            const SymmetricTensor<2, 3> green = 0.5 * (symmetrize(transpose(f) * f) - identity);
            const SymmetricTensor<2, 3> s = stress_of(green);
            const double jxw = values.JxW(q);
            // Variations with G_i = grad phi_i: dE_i = sym(F^T G_i) = sym(F_c (x) g_i) (F_c: row c_i
            // of F), dS = C : dE; r_i = S : dE_i; K_ij = (G_j S) : G_i + dS_j : dE_i, whose
            // initial-stress part is g_j . S g_i between equal components only.
            for (unsigned int i = 0; i < n; ++i)
              {
                g[i] = values.shape_grad(i, q);
                d_strain[i] = symmetrize(outer_product(f[component[i]], g[i]));
                d_stress[i] = stress_of(d_strain[i]);
                s_g[i] = s * g[i];
                cell_force(i) += (s * d_strain[i]) * jxw;
              }
            if (tangent)
              for (unsigned int i = 0; i < n; ++i)
                for (unsigned int j = 0; j <= i; ++j)
                  cell_matrix(i, j) +=
                    ((component[i] == component[j] ? g[j] * s_g[i] : 0.0) + d_stress[j] * d_strain[i]) * jxw;
          }
        for (unsigned int i = 0; i < n; ++i)
          internal_force(dofs[i]) += cell_force(i);
        if (tangent)
          for (unsigned int i = 0; i < n; ++i)
            for (unsigned int j = 0; j <= i; ++j)
              {
                if (constrained_[dofs[i]] || constrained_[dofs[j]])
                  continue;
                triplets.emplace_back(dofs[i], dofs[j], cell_matrix(i, j));
                if (i != j)
                  triplets.emplace_back(dofs[j], dofs[i], cell_matrix(i, j));
              }
      }
    if (tangent)
      {
        for (std::size_t i = 0; i < constrained_.size(); ++i)
          if (constrained_[i])
            triplets.emplace_back(i, i, 1.0);
        tangent->resize(u.size(), u.size());
        tangent->setFromTriplets(triplets.begin(), triplets.end());
      }
  }

  unsigned int FiniteStrainOnset::n_negative(const SparseMatrix &k)
  {
    // LDL^T of P K P^T (fill-reducing P, no pivoting): D has as many negative entries as K has
    // negative eigenvalues (Sylvester's law of inertia).
    Eigen::SimplicialLDLT<SparseMatrix> ldlt(k);
    if (ldlt.info() != Eigen::Success)
      throw dsem::RunFailure("finite-strain onset: the tangent could not be factorised (a zero pivot)");
    const Eigen::VectorXd d = ldlt.vectorD();
    return static_cast<unsigned int>((d.array() < 0).count());
  }

  namespace
  {
    // Supernodal Cholesky (CHOLMOD, BLAS-3): several times faster than the simplicial LDL^T on
    // these plate meshes; it fails exactly when the matrix is not positive definite.
    struct QuietCholesky : Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>>
    {
      explicit QuietCholesky(const Eigen::SparseMatrix<double> &k)
      {
        cholmod().print = 0; // failing beyond the onset is expected, not worth a warning
        compute(k);
      }
      bool positive_definite() const { return info() == Eigen::Success; }
    };
  } // namespace

  bool FiniteStrainOnset::positive_definite(const SparseMatrix &k)
  {
    return QuietCholesky(k).positive_definite();
  }

  unsigned int FiniteStrainOnset::n_negative_eigenvalues() const
  {
    Vector<double> force;
    SparseMatrix k;
    assemble(u_, force, &k);
    return n_negative(k);
  }

  bool FiniteStrainOnset::tangent_positive_definite() const
  {
    Vector<double> force;
    SparseMatrix k;
    assemble(u_, force, &k);
    return positive_definite(k);
  }

  bool FiniteStrainOnset::newton(Vector<double> &u, bool &definite) const
  {
    Vector<double> force;
    SparseMatrix k;
    double first_residual = 0;
    for (unsigned int iteration = 0; iteration < 25; ++iteration)
      {
        assemble(u, force, &k);
        Eigen::VectorXd rhs(u.size());
        double reaction_norm = 0, residual_norm = 0;
        for (unsigned int i = 0; i < u.size(); ++i)
          {
            rhs[i] = constrained_[i] ? 0.0 : -force(i);
            (constrained_[i] ? reaction_norm : residual_norm) += force(i) * force(i);
          }
        residual_norm = std::sqrt(residual_norm);
        reaction_norm = std::sqrt(reaction_norm);
        if (iteration == 0)
          first_residual = residual_norm;
        // Converged: the free residual small against the reactions or the step's first residual.
        if (residual_norm <= 1e-9 * std::max(reaction_norm, first_residual) && iteration > 0)
          {
            // k is the tangent at the equilibrium: its definiteness without another assembly.
            definite = QuietCholesky(k).positive_definite();
            return true;
          }
        Eigen::VectorXd du;
        const QuietCholesky cholesky(k);
        if (cholesky.positive_definite())
          du = cholesky.solve(rhs);
        else
          {
            // Beyond the onset (bisection) the tangent is indefinite: LDL^T without pivoting.
            const Eigen::SimplicialLDLT<SparseMatrix> ldlt(k);
            if (ldlt.info() != Eigen::Success)
              return false;
            du = ldlt.solve(rhs);
          }
        if (!du.allFinite())
          return false;
        for (unsigned int i = 0; i < u.size(); ++i)
          u(i) += du[i];
      }
    return false;
  }

  void FiniteStrainOnset::equilibrate(double t)
  {
    Vector<double> u = u_;
    double reached = time_;
    double increment = t - time_;
    unsigned int n_halvings = 0;
    if (!(reached < t))
      definite_ = tangent_positive_definite();
    while (reached < t)
      {
        const double target = std::min(t, reached + increment);
        Vector<double> trial = u;
        // Prescribed values at the target; the first Newton iteration spreads them.
        for (const auto &d : problem_.dirichlet_dofs())
          trial(d.dof) = problem_.prescribed_value(d, target);
        if (newton(trial, definite_))
          {
            u = trial;
            reached = target;
          }
        else if (++n_halvings > 8)
          throw dsem::RunFailure("finite-strain onset: no equilibrium at t = " + std::to_string(target) +
                                 " (Newton failed after 8 halvings of the load increment)");
        else
          increment /= 2;
      }
    u_ = u;
    time_ = t;
    ++n_solves_;
  }

  Tensor<1, 3> FiniteStrainOnset::reaction(const RegionSelection &region) const
  {
    Vector<double> force;
    assemble(u_, force, nullptr);
    Tensor<1, 3> r;
    for (const auto &[dof, component] : region.dofs())
      r[component] += force(dof);
    return r;
  }

  FiniteStrainOnset::Onset FiniteStrainOnset::find_onset(double t_guess, double first, double step,
                                                         unsigned int n_bisections)
  {
    const unsigned int solves_before = n_solves_;
    double below = 0, above = 0;
    Vector<double> u_below = u_;
    // Equilibrium at t (from the current state), which then brackets the onset from one side.
    auto probe = [&](double t) {
      equilibrate(t);
      const bool definite = definite_;
      if (definite)
        {
          below = t;
          u_below = u_;
        }
      else
        above = t;
      if (progress_)
        progress_(t, definite, below, above);
    };
    for (unsigned int k = 0; k <= 40 && above == 0; ++k)
      probe(t_guess * (first + step * k));
    if (above == 0)
      throw dsem::RunFailure("finite-strain onset: the tangent stays positive definite up to t = " +
                             std::to_string(t_guess * (first + step * 40)));
    if (below == 0)
      throw dsem::RunFailure("finite-strain onset: the tangent is indefinite already at t = " +
                             std::to_string(t_guess * first) + ", the first point of the march (start lower)");
    for (unsigned int b = 0; b < n_bisections; ++b)
      {
        u_ = u_below;
        time_ = below;
        probe(0.5 * (below + above));
      }
    u_ = u_below;
    time_ = below;
    return {below, (above - below) / below, n_solves_ - solves_before};
  }

  FiniteStrainOnset::Onset FiniteStrainOnset::linearised_onset(double t1, double t_max, unsigned int n_bisections)
  {
    const unsigned int solves_before = n_solves_;
    Vector<double> force;
    SparseMatrix k0, k1;
    const Vector<double> zero(u_.size());
    assemble(zero, force, &k0);
    u_ = zero;
    time_ = 0;
    equilibrate(t1);
    assemble(u_, force, &k1);
    const SparseMatrix slope = (k1 - k0) / t1;
    auto definite = [&](double t) { return positive_definite(SparseMatrix(k0 + t * slope)); };
    if (definite(t_max))
      throw dsem::RunFailure("finite-strain onset: the linearised tangent stays positive definite up to t = " +
                             std::to_string(t_max));
    double below = 0, above = t_max;
    for (unsigned int b = 0; b < n_bisections; ++b)
      {
        const double middle = 0.5 * (below + above);
        (definite(middle) ? below : above) = middle;
      }
    return {below, (above - below) / below, n_solves_ - solves_before};
  }
} // namespace fem
