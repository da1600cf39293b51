// Both sides of a hybrid run as XDMF + HDF5 that ParaView opens (Xdmf3 reader): NAME_fem.xdmf
// indexes the FE mesh (NAME_fem_mesh.h5 once, NAME_fem_NNNNNN.h5 per output, written by all MPI
// ranks through deal.II's parallel HDF5: displacement, cell fields fem_weight, zone, MPI rank)
// and NAME_dsem.xdmf the lattice (NAME_dsem.h5, sphere centres as points: displacement per
// output, dsem_weight, tied and radius stored once). Both carry reference coordinates plus the
// displacement, so "Warp By Vector" on each shows the deformed hybrid. Each index is rewritten
// after its data, so it never lists data that is not on disk.
//
// FE nodes that only core cells touch (w_F = 0) are no unknowns; in the output they take the
// lattice's displacement (trilinear in its cube) so the FE mesh is not left undeformed there.
#pragma once

#include "coupling/HybridProblem.h"
#include "dsem/io/XdmfPointWriter.h"

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace fem
{
  class XdmfFieldSeries;
}

namespace coupling
{
  class HybridOutput
  {
  public:
    HybridOutput(const HybridProblem &problem, const std::filesystem::path &directory, const std::string &name = "hybrid");
    ~HybridOutput();
    // Collective. Writes one output at time `time`.
    void write(double time);
    std::string fem_file() const { return name_ + "_fem.xdmf"; }
    std::string lattice_file() const { return name_ + "_dsem.xdmf"; }

  private:
    void write_lattice(double time);

    const HybridProblem &problem_;
    std::filesystem::path directory_;
    std::string name_;
    std::unique_ptr<fem::XdmfFieldSeries> fem_fields_; // created at the first output
    std::unique_ptr<dsem::XdmfPointWriter> lattice_; // the root rank's
    std::vector<double> reference_positions_;        // n x 3, the lattice's points
  };
} // namespace coupling
