#include "fem/LinearBuckling.h"
#include "fem/XdmfFieldSeries.h"

#include "dsem/base/InputError.h"
#include "dsem/base/RunFailure.h"
#include "dsem/base/Stopwatch.h"
#include "fem/LinearSolver.h"

#include <deal.II/base/mpi.h>
#include <deal.II/lac/parpack_solver.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/trilinos_solver.h>
#include <deal.II/numerics/data_out.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <sstream>

namespace fem
{
  using namespace dealii;

  namespace
  {
    // K^-1 from one MUMPS factorisation, applied at every Lanczos step (ARPACK's "inverse").
    class FactorizedInverse
    {
    public:
      explicit FactorizedInverse(TrilinosWrappers::SolverDirect &solver)
        : solver_(solver)
      {}
      void vmult(LinearBuckling::VectorType &dst, const LinearBuckling::VectorType &src) const
      {
        solver_.solve(dst, src);
      }

    private:
      TrilinosWrappers::SolverDirect &solver_;
    };
  } // namespace

  LinearBuckling::LinearBuckling(SolidMechanicsProblem &problem, const FemSettings::Buckling &settings)
    : problem_(problem)
    , settings_(settings)
  {
    if (problem.is_plastic())
      throw dsem::InputError("Material/plasticity", "j2",
                             "none for a linear buckling analysis (its prestress is linear elastic)");
    if (settings.n_modes < 1 || settings.n_modes > 50)
      throw dsem::InputError("Buckling/number of modes", std::to_string(settings.n_modes), "an integer in [1, 50]");
    if (!(settings.reference_time > 0) || !std::isfinite(settings.reference_time))
      throw dsem::InputError("Buckling/reference time", std::to_string(settings.reference_time), "a time in (0, inf)");
    if (!(settings.tolerance > 0 && settings.tolerance < 1e-2))
      throw dsem::InputError("Buckling/eigen tolerance", std::to_string(settings.tolerance), "a value in (0, 0.01)");
    if (settings.max_iterations < 1)
      throw dsem::InputError("Buckling/max iterations", "0", "an integer in [1, 100000]");
    // ARPACK needs more than 2 nev + 1 Lanczos vectors and fewer than n.
    const types::global_dof_index n_dofs = problem.n_dofs();
    n_arnoldi_vectors_ = static_cast<unsigned int>(
      std::min<types::global_dof_index>(std::max(2 * settings.n_modes + 2, 20u), n_dofs - 1));
    if (n_arnoldi_vectors_ <= 2 * settings.n_modes + 1)
      throw dsem::InputError("Buckling/number of modes", std::to_string(settings.n_modes),
                             "at most " + std::to_string((n_dofs - 3) / 2) + " for this mesh of " +
                               std::to_string(n_dofs) + " DoFs");
  }

  StaticSolver::StepReport LinearBuckling::compute_prestress()
  {
    AssertThrow(problem_.time() == 0, ExcMessage("LinearBuckling: the prestress is computed from the unloaded state"));
    StaticSolver solver(problem_);
    const StaticSolver::StepReport report = solver.advance_to(settings_.reference_time);
    prestress_work_ = solver.external_work();
    has_prestress_ = true;
    return report;
  }

  void LinearBuckling::solve()
  {
    AssertThrow(has_prestress_, ExcMessage("LinearBuckling::solve() needs compute_prestress() first"));
    const MPI_Comm comm = problem_.mpi_communicator();
    const IndexSet &owned = problem_.locally_owned_dofs();
    const AffineConstraints<double> &constraints = problem_.homogeneous_constraints();

    dsem::Stopwatch start;
    MatrixType stiffness, minus_geometric;
    problem_.assemble_elastic_stiffness(stiffness, &constraints);
    problem_.assemble_geometric_stiffness(minus_geometric, &constraints);
    // The condensation put a positive entry on the diagonal of every constrained DoF; in K_sigma
    // it would make theta = -K_sigma,ii / K_ii a spurious eigenvalue, so it must be zero.
    for (const auto dof : owned)
      if (constraints.is_constrained(dof))
        minus_geometric.set(dof, dof, 0.0);
    minus_geometric.compress(VectorOperation::insert);
    minus_geometric *= -1.0;
    assembly_seconds_ = start.seconds();

    const unsigned int n_wanted = settings_.n_modes;

    start.restart();
    SolverControl direct_control(1, 0);
    TrilinosWrappers::SolverDirect direct(direct_control,
                                          TrilinosWrappers::SolverDirect::AdditionalData(false, LinearSolver::direct_package()));
    try
      {
        direct.initialize(stiffness);
      }
    catch (const std::exception &e)
      {
        throw dsem::RunFailure(std::string("linear buckling: the elastic stiffness could not be factorised (do the "
                                           "constraints prevent every rigid-body motion?): ") + e.what());
      }
    factorization_seconds_ = start.seconds();

    // Scale of theta: max_i |K_sigma,ii| / K_ii, the Rayleigh quotients of unit vectors. A theta
    // below 1e-10 of it is round-off around zero (constrained DoFs, or a load in tension), a
    // factor lambda beyond 1e10 times that of the stiffest local mode: not a buckling mode.
    double theta_scale = 0;
    for (const auto dof : owned)
      theta_scale = std::max(theta_scale, std::abs(minus_geometric.diag_element(dof)) / stiffness.diag_element(dof));
    theta_scale = Utilities::MPI::max(theta_scale, comm);
    const double zero = 1e-10 * theta_scale;
    modes_.clear();
    n_nonpositive_ = 0;
    if (!(theta_scale > 0))
      return; // no prestress at all (no load at the reference time): nothing can buckle

    // Largest |theta| rather than largest theta: when fewer than n_modes positive theta exist
    // (parts in tension, or none under a pulling load), "largest algebraic" asks Lanczos for
    // members of the cluster at theta = 0 and never converges (measured: 1000 restarts on a plate
    // in tension), while the largest magnitudes are always well separated from it. Negative
    // theta can crowd out positive ones, so the request grows (x2, up to 8 n_modes) while
    // negatives were returned and positives are missing. If negatives still crowd them out
    // (a tension load whose reverse buckles globally at a far lower load than the local
    // compression zones buckle), "largest algebraic" is tried with a restart budget of at most
    // 300; its result is kept when it has more positive theta.
    start.restart();
    const FactorizedInverse inverse(direct);
    using Eigensolver = PArpackSolver<VectorType>;
    const types::global_dof_index n_dofs = problem_.n_dofs();
    std::vector<std::complex<double>> theta;
    std::vector<VectorType> vectors;
    auto lanczos = [&](const typename Eigensolver::WhichEigenvalues which, const unsigned int n_request,
                       const unsigned int max_iterations, std::vector<std::complex<double>> &values,
                       std::vector<VectorType> &modes) {
      const unsigned int n_lanczos = static_cast<unsigned int>(
        std::min<types::global_dof_index>(std::max(2 * n_request + 2, 20u), n_dofs - 1));
      n_arnoldi_vectors_ = n_lanczos;
      const typename Eigensolver::AdditionalData data(n_lanczos, which, true, 2);
      SolverControl control(max_iterations, settings_.tolerance);
      Eigensolver eigensolver(control, comm, data);
      eigensolver.reinit(owned);
      values.assign(n_request, 0.0);
      modes.assign(n_request, VectorType(owned, comm));
      eigensolver.solve(minus_geometric, stiffness, inverse, values, modes, n_request);
    };
    auto count = [&](const std::vector<std::complex<double>> &values, unsigned int &positive, unsigned int &negative) {
      positive = negative = 0;
      for (const auto &t : values)
        {
          positive += t.real() > zero;
          negative += t.real() < -zero;
        }
    };
    unsigned int n_request = n_wanted, n_positive = 0, n_negative = 0;
    selection_ = "largest magnitude";
    while (true)
      {
        try
          {
            lanczos(Eigensolver::largest_magnitude, n_request, settings_.max_iterations, theta, vectors);
          }
        catch (const std::exception &e)
          {
            std::ostringstream s;
            s << "linear buckling: ARPACK did not deliver the " << n_request << " largest |1/lambda| with "
              << n_arnoldi_vectors_ << " Lanczos vectors in " << settings_.max_iterations
              << " iterations (raise Buckling/max iterations or lower the number of modes): " << e.what();
            throw dsem::RunFailure(s.str());
          }
        count(theta, n_positive, n_negative);
        const unsigned int next = 2 * n_request;
        if (n_positive >= n_wanted || n_negative == 0 || next > 8 * n_wanted || 2 * next + 1 >= n_dofs - 1)
          break;
        n_request = next;
      }
    if (n_positive < n_wanted && n_negative > 0)
      {
        std::vector<std::complex<double>> la_theta;
        std::vector<VectorType> la_vectors;
        try
          {
            lanczos(Eigensolver::algebraically_largest, n_wanted, std::min(settings_.max_iterations, 300u), la_theta,
                    la_vectors);
            unsigned int la_positive = 0, la_negative = 0;
            count(la_theta, la_positive, la_negative);
            if (la_positive > n_positive)
              {
                theta.swap(la_theta);
                vectors.swap(la_vectors);
                n_request = n_wanted;
                n_positive = la_positive;
                selection_ = "largest algebraic";
              }
          }
        catch (const std::exception &)
          {
            // Not converged: the cluster at zero was reached, i.e. there are not n_modes
            // positive theta beyond those already found.
          }
      }
    eigensolver_seconds_ = start.seconds();

    n_nonpositive_ = n_request - n_positive;
    VectorType k_phi(owned, comm), a_phi(owned, comm);
    for (unsigned int i = 0; i < n_request; ++i)
      {
        const double t = theta[i].real();
        if (!(t > zero))
          continue;
        Mode mode;
        mode.factor = 1 / t;
        mode.shape = vectors[i];
        stiffness.vmult(k_phi, mode.shape);
        minus_geometric.vmult(a_phi, mode.shape);
        const double k_norm = k_phi.l2_norm();
        k_phi.add(-mode.factor, a_phi);
        mode.residual = k_phi.l2_norm() / k_norm;
        // Scale to max |u_i| = 1, largest entry positive.
        double largest = 0, smallest = 0;
        for (const auto dof : owned)
          {
            largest = std::max(largest, static_cast<double>(mode.shape(dof)));
            smallest = std::min(smallest, static_cast<double>(mode.shape(dof)));
          }
        largest = Utilities::MPI::max(largest, comm);
        smallest = Utilities::MPI::min(smallest, comm);
        mode.shape *= (largest >= -smallest ? 1.0 : -1.0) / std::max(largest, -smallest);
        modes_.push_back(std::move(mode));
      }
    std::sort(modes_.begin(), modes_.end(), [](const Mode &a, const Mode &b) { return a.factor < b.factor; });
    if (modes_.size() > n_wanted)
      modes_.resize(n_wanted);
  }

  void LinearBuckling::write_modes(const std::filesystem::path &directory, const std::string &name) const
  {
    const MPI_Comm comm = problem_.mpi_communicator();
    XdmfFieldSeries series(directory, name, comm, 1);
    VectorType ghosted(problem_.locally_owned_dofs(), problem_.locally_relevant_dofs(), comm);
    const std::vector<std::string> names(3, "mode_shape");
    const std::vector<DataComponentInterpretation::DataComponentInterpretation> kind(
      3, DataComponentInterpretation::component_is_part_of_vector);
    for (std::size_t k = 0; k < modes_.size(); ++k)
      {
        ghosted = modes_[k].shape;
        DataOut<3> data_out;
        data_out.attach_dof_handler(problem_.dof_handler());
        data_out.add_data_vector(ghosted, names, DataOut<3>::type_dof_data, kind);
        data_out.build_patches(problem_.mapping(), problem_.settings().degree);
        series.write(data_out, double(k + 1)); // the mode number as its "time"
      }
  }
} // namespace fem
