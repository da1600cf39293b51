#include "fem/LinearSolver.h"

#include "fem/SolidMechanicsProblem.h"

#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/component_mask.h>
#include <deal.II/lac/solver_cg.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_solver.h>

#include <Epetra_MultiVector.h>
#include <Teuchos_ParameterList.hpp>

#include <cmath>

namespace fem
{
  using namespace dealii;

  LinearSolver::LinearSolver(const SolidMechanicsProblem &problem, bool rotations)
    : type_(problem.settings().linear_solver)
    , tolerance_(problem.settings().linear_tolerance)
    , degree_(problem.settings().degree)
    , rotations_(rotations)
  {
    if (type_ != FemSettings::LinearSolver::cg_amg)
      return;
    DoFTools::extract_constant_modes(problem.dof_handler(), ComponentMask(3, true), translation_modes_);
    // Rigid-body modes at the owned DoFs, in the order of the owned index set (the row map).
    const IndexSet &owned = problem.locally_owned_dofs();
    const std::size_t n = owned.n_elements();
    rigid_body_modes_.assign(6 * n, 0.0);
    Point<3> centre;
    for (unsigned int d = 0; d < 3; ++d)
      centre[d] = 0.5 * (problem.lower_bounds()[d] + problem.upper_bounds()[d]);
    std::size_t i = 0;
    for (const auto dof : owned)
      {
        const unsigned int c = problem.dof_component(dof);
        const Tensor<1, 3> x = problem.support_point(dof) - centre;
        rigid_body_modes_[c * n + i] = 1.0; // translation along c
        // Rotation about axis a: u = e_a x x, component c of it.
        for (unsigned int a = 0; a < 3; ++a)
          {
            Tensor<1, 3> e;
            e[a] = 1;
            rigid_body_modes_[(3 + a) * n + i] = cross_product_3d(e, x)[c];
          }
        ++i;
      }
  }

  unsigned int LinearSolver::solve(const MatrixType &matrix, VectorType &x, const VectorType &b)
  {
    if (type_ == FemSettings::LinearSolver::direct)
      {
        SolverControl control(1, 0);
        TrilinosWrappers::SolverDirect solver(control, TrilinosWrappers::SolverDirect::AdditionalData(false, direct_package()));
        try
          {
            solver.solve(matrix, x, b);
          }
        catch (const std::exception &e)
          {
            throw Failure(std::string("direct solver failed (singular stiffness? check that the constraints "
                                      "prevent every rigid-body motion): ") + e.what());
          }
        double norm = x.l2_norm();
        if (!std::isfinite(norm))
          throw Failure("direct solver returned a non-finite solution (singular stiffness? check that the "
                        "constraints prevent every rigid-body motion)");
        last_iterations_ = 1;
        return 1;
      }

    TrilinosWrappers::PreconditionAMG::AdditionalData data;
    data.elliptic = true;
    data.higher_order_elements = degree_ > 1;
    data.smoother_sweeps = 2;
    data.aggregation_threshold = 0.02;
    data.constant_modes = translation_modes_;
    Teuchos::ParameterList parameters;
    std::unique_ptr<Epetra_MultiVector> translations;
    data.set_parameters(parameters, translations, matrix);
    if (rotations_)
      {
        // Replace the translation-only null space by translations + rotations.
        parameters.set("null space: type", "pre-computed");
        parameters.set("null space: dimension", 6);
        parameters.set("null space: vectors", rigid_body_modes_.data());
      }
    TrilinosWrappers::PreconditionAMG amg;
    amg.initialize(matrix, parameters);

    const double b_norm = b.l2_norm();
    SolverControl control(5000, tolerance_ * b_norm);
    SolverCG<VectorType> cg(control);
    try
      {
        cg.solve(matrix, x, b, amg);
      }
    catch (const SolverControl::NoConvergence &e)
      {
        throw Failure("CG + AMG did not converge in " + std::to_string(e.last_step) +
                      " iterations (residual " + std::to_string(e.last_residual) + " vs " +
                      std::to_string(tolerance_ * b_norm) + "); try linear solver = direct");
      }
    last_iterations_ = control.last_step();
    return last_iterations_;
  }
} // namespace fem
