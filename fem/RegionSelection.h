// A scene region (dsem::Region) resolved on the FE mesh: the degrees of freedom whose support
// points lie in it (for constraints and reactions) and, on request, the weights of the linear
// functional "mean over the region" (for distributed forces and probes).
//
// The mean is taken over the geometric entities the region covers, so that a total force spread
// with these weights is the consistent load of a uniform traction:
//   bounding face x- ... z+        -> boundary faces on that plane (area mean)
//   box flat in two directions     -> mesh edges inside it (a line; length mean)
//   box flat in one direction      -> cell faces inside it (a surface patch; area mean)
//   other box, all                 -> cells inside it (volume mean)
//   point                          -> the nearest node (support point)
// A box that contains nodes but no whole entity of its kind falls back to the plain mean over
// its nodes. weight_i = int_entity phi_i / measure, so the weights of one component sum to 1.
#pragma once

#include "dsem/model/Region.h"

#include <deal.II/base/types.h>
#include <deal.II/lac/trilinos_vector.h>

#include <string>
#include <utility>
#include <vector>

namespace fem
{
  class SolidMechanicsProblem;

  class RegionSelection
  {
  public:
    enum class Measure
    {
      point,   // the nearest node
      nodes,   // plain node mean (fallback)
      line,    // length
      surface, // area
      volume   // volume
    };

    // parameter: the scene parameter the region came from (named in the error). Throws
    // dsem::InputError if the region contains no node of the mesh.
    RegionSelection(const dsem::Region &region, const SolidMechanicsProblem &problem, const std::string &parameter,
                    bool with_weights);

    const dsem::Region &region() const { return region_; }
    // Locally relevant DoFs (owned and ghost) in the region, with their vector component.
    const std::vector<std::pair<dealii::types::global_dof_index, unsigned int>> &dofs() const { return dofs_; }
    // Number of distinct nodes (support points) in the region, over all ranks.
    std::size_t n_nodes() const { return n_nodes_; }
    Measure measure_kind() const { return measure_kind_; }
    // Length, area or volume of the covered entities (1 for point and node means).
    double measure() const { return measure_; }
    bool has_weights() const { return has_weights_; }
    // Owned vector: mean_c(u) = sum over DoFs i of component c of weight_i * u_i.
    const dealii::TrilinosWrappers::MPI::Vector &mean_weights() const { return weights_; }

    static const char *measure_name(Measure m);

  private:
    void select_dofs(const SolidMechanicsProblem &problem, const std::string &parameter);
    void compute_weights(const SolidMechanicsProblem &problem);
    bool contains(const std::array<double, 3> &x, const SolidMechanicsProblem &problem) const;

    dsem::Region region_;
    std::vector<std::pair<dealii::types::global_dof_index, unsigned int>> dofs_;
    std::size_t n_nodes_ = 0;
    Measure measure_kind_ = Measure::nodes;
    double measure_ = 1.0;
    bool has_weights_ = false;
    dealii::TrilinosWrappers::MPI::Vector weights_;
    std::array<double, 3> nearest_point_{{0, 0, 0}}; // point regions: the chosen node
  };
} // namespace fem
