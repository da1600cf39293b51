// Both sides of a hybrid run as one ParaView collection: NAME.pvd lists, per output time, part 0
// = the FE mesh (NAME_fem_NNNN.pvtu with one .vtu per MPI rank: displacement, cell fields
// fem_weight, zone, MPI rank) and part 1 = the lattice (NAME_dsem_NNNN.vtu, sphere centres as
// vertices: displacement, dsem_weight, tied, radius). Both carry reference coordinates plus the
// displacement, so one "Warp By Vector" shows the deformed hybrid. The .pvd is rewritten
// atomically after every complete output, so it never lists files that are not on disk.
//
// FE nodes that only core cells touch (w_F = 0) are no unknowns; in the output they take the
// lattice's displacement (trilinear in its cube) so the FE mesh is not left undeformed there.
#pragma once

#include "coupling/HybridProblem.h"

#include <filesystem>
#include <string>
#include <vector>

namespace coupling
{
  class HybridOutput
  {
  public:
    HybridOutput(const HybridProblem &problem, const std::filesystem::path &directory, const std::string &name = "hybrid");
    // Collective. Writes one output at time `time`.
    void write(double time);
    std::string collection_file() const { return name_ + ".pvd"; }
    unsigned int n_outputs() const { return n_outputs_; }

  private:
    void write_lattice(const std::filesystem::path &file) const;

    const HybridProblem &problem_;
    std::filesystem::path directory_;
    std::string name_;
    unsigned int n_outputs_ = 0;
    std::vector<std::pair<double, std::array<std::string, 2>>> entries_;
  };
} // namespace coupling
