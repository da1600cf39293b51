// One DSEM run of a scene: builds the DsemSystem, chooses and checks the time step, then runs
// the analysis the model asks for (static: Newton or dynamic relaxation per load step; dynamic:
// central differences) and writes fields, histories, progress and the summary data.
#pragma once

#include "dsem/base/VectorField.h"
#include "dsem/io/RunFolder.h"
#include "dsem/system/DsemSystem.h"

#include <nlohmann/json.hpp>

#include <memory>

namespace dsem
{
  class DsemSimulation
  {
  public:
    // Throws dsem::InputError (bad lattice, a fixed time step above the stability bound, ...).
    DsemSimulation(const Model &model, const DsemSettings &settings,
                   const CubicLattice::BondPredicate &bond_filter = {});

    // Runs to the end; fills `summary`. Throws dsem::RunFailure when the run cannot finish.
    void run(RunFolder &folder, nlohmann::json &summary);

    const DsemSystem &system() const { return *system_; }
    DsemSystem &system() { return *system_; }
    // Explicit time step (dynamic analysis or dynamic relaxation).
    double time_step() const { return time_step_; }
    const VectorField &displacement() const { return u_; }

  private:
    void run_dynamic(RunFolder &folder, nlohmann::json &summary);
    void run_static(RunFolder &folder, nlohmann::json &summary);
    void describe(RunFolder &folder, nlohmann::json &summary) const;

    std::unique_ptr<DsemSystem> system_;
    double time_step_ = 0;
    VectorField u_;
  };
} // namespace dsem
