# fem: deal.II finite-element module -- 3D small-strain J2 elastoplastic solids on a
# parallel::distributed mesh, static (Newton) and explicit dynamic solvers, post-processing.
# Few translation units on purpose: each deal.II one costs ~30-40 s and ~1.5-1.9 GB to compile.
add_library(fem
  J2Plasticity.cpp
  RegionSelection.cpp
  SolidMechanicsProblem.cpp
  LinearSolver.cpp
  StaticSolver.cpp
  FemCheckpoint.cpp
  ExplicitDynamics.cpp
  FemPostProcessor.cpp
  LinearBuckling.cpp
  SlitMesh.cpp
  FiniteStrainOnset.cpp
)
target_include_directories(fem PUBLIC ${PROJECT_SOURCE_DIR})
dsemfem_setup_dealii_target(fem)
# CHOLMOD (found by dsem/): the supernodal Cholesky of FiniteStrainOnset.
target_include_directories(fem SYSTEM PRIVATE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(fem dsem_base Eigen3::Eigen ${CHOLMOD_LIBRARY})
