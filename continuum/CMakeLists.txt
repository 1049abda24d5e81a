# The 1D Jenkins-Richman granular-hydrodynamics solver on PETSc and SUNDIALS.
file(GLOB CONTINUUM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# An area with no sources yet is an interface library, so the rest still configures.
if(CONTINUUM_SOURCES)
  add_library(granshock_continuum STATIC ${CONTINUUM_SOURCES})
  set(vis PUBLIC)
else()
  add_library(granshock_continuum INTERFACE)
  set(vis INTERFACE)
endif()
target_link_libraries(granshock_continuum ${vis} granshock_shock MPI::MPI_CXX PkgConfig::PETSC
  SUNDIALS::cvode_shared SUNDIALS::arkode_shared SUNDIALS::nvecserial_shared SUNDIALS::nvecpetsc_shared
  SUNDIALS::sunlinsolband_shared SUNDIALS::sunmatrixband_shared SUNDIALS::sunnonlinsolpetscsnes_shared
  Eigen3::Eigen)
