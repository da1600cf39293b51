# dsem: the deal.II-free part of dsemfem. dsem_base holds what every module shares (errors,
# run folders, writers, the method-independent model); dsem holds the sphere-lattice method.
add_library(dsem_base
  base/InputError.cpp
  base/ParameterRange.cpp
  io/AtomicFile.cpp
  io/CheckpointFile.cpp
  io/CheckpointRotation.cpp
  io/CsvWriter.cpp
  io/ProgressLine.cpp
  io/RunFolder.cpp
  io/XdmfPointWriter.cpp
  model/Crack.cpp
  model/Region.cpp
  model/SceneText.cpp
  model/TimeFunction.cpp
)
target_include_directories(dsem_base PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(dsem_base SYSTEM PUBLIC ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(dsem_base PUBLIC ${HDF5_C_DEFINITIONS})
target_compile_options(dsem_base PRIVATE ${DSEMFEM_DSEM_FLAGS})
target_link_libraries(dsem_base PUBLIC ${HDF5_C_LIBRARIES} MPI::MPI_C nlohmann_json::nlohmann_json)

# The sphere-lattice method. Eigen for sparse tangents; CHOLMOD (SuiteSparse) for their
# supernodal Cholesky factorisation.
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
add_library(dsem
  bonds/ElasticRowKernel.cpp
  bonds/InternalForce.cpp
  bonds/LatticeStiffness.cpp
  bonds/TangentStiffness.cpp
  calibration/PlateCellProblem.cpp
  calibration/SeedClassCalibration.cpp
  calibration/StiffnessCalibration.cpp
  contact/PenaltyContact.cpp
  integrators/ExplicitIntegrator.cpp
  integrators/StableTimeStep.cpp
  io/DsemCheckpoint.cpp
  io/DsemOutput.cpp
  io/LatticeProbe.cpp
  lattice/CubicLattice.cpp
  parallel/DistributedExplicitSolver.cpp
  parallel/SlabDecomposition.cpp
  parallel/SlabLattice.cpp
  parallel/SlabOutput.cpp
  plasticity/J2ReturnMapping.cpp
  plasticity/SpherePlasticity.cpp
  solvers/DynamicRelaxationSolver.cpp
  solvers/StabilityAnalysis.cpp
  solvers/StaticNewtonSolver.cpp
  system/DsemSimulation.cpp
  system/DsemSystem.cpp
)
target_include_directories(dsem SYSTEM PUBLIC ${CHOLMOD_INCLUDE_DIR})
target_compile_options(dsem PRIVATE ${DSEMFEM_DSEM_FLAGS})
target_link_libraries(dsem PUBLIC dsem_base Eigen3::Eigen ${CHOLMOD_LIBRARY} OpenMP::OpenMP_CXX)
