# The event-driven MD engine: inelastic, frictional hard spheres on an oscillating plate.
file(GLOB MD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# An area with no sources yet is an interface library, so the rest still configures.
if(MD_SOURCES)
  add_library(granshock_md STATIC ${MD_SOURCES})
  set(vis PUBLIC)
else()
  add_library(granshock_md INTERFACE)
  set(vis INTERFACE)
endif()
target_link_libraries(granshock_md ${vis} granshock_shock MPI::MPI_CXX)
