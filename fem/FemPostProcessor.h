// Post-processing of a SolidMechanicsProblem state: recovered stress and plastic-strain fields,
// values at arbitrary points, section force resultants, plastic-zone data and XDMF+HDF5 output.
//
// Stress recovery: on each cell the quadrature-point stresses, von Mises stress and equivalent
// plastic strain are projected (local L2, FETools) onto FE_DGQ(degree); with (degree+1)^3 Gauss
// points this interpolates them, and reproduces the stress of an elastic Q_k field exactly.
//
// Section resultant F_c = int_{x_axis = position} sigma_{c,axis} dA: 2D Gauss quadrature of the
// recovered stress on the cut of every cell crossing the plane. The cut must be parallel to a pair
// of faces of each cell it crosses (x_axis depends on one reference coordinate: box meshes and
// meshes extruded along the axis); a cut on a face shared by two cells takes the mean of both.
//
// Call update() after the state changed and before sampling, section forces or output.
#pragma once

#include "fem/SolidMechanicsProblem.h"

#include <deal.II/base/data_out_base.h>
#include <deal.II/base/mpi_remote_point_evaluation.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/lac/full_matrix.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace fem
{
  class XdmfFieldSeries;

  class FemPostProcessor
  {
  public:
    using VectorType = SolidMechanicsProblem::VectorType;

    struct PointSample
    {
      bool found = false;
      dealii::Tensor<1, 3> displacement;
      dealii::SymmetricTensor<2, 3> stress;
      double von_mises = 0;
      double plastic_strain = 0; // equivalent plastic strain
    };

    struct CellPlasticity
    {
      dealii::Point<3> centre;
      double volume = 0;
      double mean_plastic_strain = 0;
      double max_plastic_strain = 0;
    };

    explicit FemPostProcessor(const SolidMechanicsProblem &problem);
    ~FemPostProcessor();

    void update();

    // Points evaluated repeatedly (sample lines) are registered once; returns an id.
    unsigned int register_points(const std::vector<dealii::Point<3>> &points);
    bool all_points_found(unsigned int id) const;
    std::vector<PointSample> sample(unsigned int id) const;
    std::vector<PointSample> sample(const std::vector<dealii::Point<3>> &points) const;

    // Throws std::invalid_argument when the plane misses the body or cuts a cell obliquely.
    dealii::Tensor<1, 3> section_force(unsigned int axis, double position) const;
    // The same resultant from nodal forces, for a plane on cell faces: the internal minus the
    // distributed external forces of the cells on the negative side, summed over the free nodes
    // on the plane -- the force the positive side exerts on the negative side through them, in
    // exact discrete equilibrium with the loads and reactions. Nodes on supports are left out
    // (their force goes to the support). Throws std::invalid_argument if the plane is not on
    // cell faces.
    dealii::Tensor<1, 3> section_force_from_nodal_forces(unsigned int axis, double position) const;
    bool plane_on_cell_faces(unsigned int axis, double position) const;
    // Checks that section_force() can integrate this cut; returns an explanation if not.
    std::string check_section(unsigned int axis, double position) const;

    // Locally owned cells.
    std::vector<CellPlasticity> cell_plasticity() const;
    // Volume where the equivalent plastic strain exceeds threshold (quadrature weights).
    double plastic_volume(double threshold = 0) const;
    double max_plastic_strain() const;
    double max_von_mises() const;

    // directory/name.xdmf indexing directory/name_mesh.h5 and one directory/name_NNNNNN.h5 per
    // call: displacement, stress components, von Mises, equivalent plastic strain, MPI rank.
    // One series per post-processor: directory and name are those of the first call.
    void write_fields(const std::filesystem::path &directory, const std::string &name, double time);
    unsigned int n_field_outputs() const;

    const dealii::DoFHandler<3> &stress_dof_handler() const { return dg_dof_handler_; }
    const VectorType &stress_field() const { return dg_ghosted_; }
    // Components of the recovered field, in order.
    static const std::vector<std::string> &field_names();

  private:
    std::vector<PointSample> sample(const dealii::Utilities::MPI::RemotePointEvaluation<3> &cache,
                                    unsigned int n_points) const;

    const SolidMechanicsProblem &problem_;
    dealii::FESystem<3> dg_fe_;
    dealii::DoFHandler<3> dg_dof_handler_;
    VectorType dg_owned_;
    VectorType dg_ghosted_;
    dealii::FullMatrix<double> projection_;
    std::vector<std::unique_ptr<dealii::Utilities::MPI::RemotePointEvaluation<3>>> caches_;
    std::vector<std::size_t> cache_sizes_;
    std::unique_ptr<XdmfFieldSeries> fields_; // created at the first write_fields
  };
} // namespace fem
