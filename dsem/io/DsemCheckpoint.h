// Checkpoints of explicit DSEM runs (HDF5): the integrator's full state (displacements, half-step
// velocities, forces, energies, time and step), the plastic state and the bond states (broken
// bonds stay broken), plus a fingerprint of the scene. Written to a temporary file that is renamed
// over the target, so a crash never leaves a half-written checkpoint; read back only into the
// scene it was written for.
#pragma once

#include "dsem/integrators/ExplicitIntegrator.h"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace dsem
{
  class DsemCheckpoint
  {
  public:
    struct Content
    {
      std::string fingerprint;
      ExplicitIntegrator::Snapshot snapshot;
      std::vector<std::uint8_t> bond_states;
    };

    static void write(const std::filesystem::path &file, const Content &content);
    // Throws dsem::InputError (parameter "--restart") when the file is missing, corrupt, not a
    // DSEM checkpoint, or written for another scene (fingerprint mismatch).
    static Content read(const std::filesystem::path &file, const std::string &expected_fingerprint);
  };
} // namespace dsem
