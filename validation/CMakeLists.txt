# Comparisons, reports, regression checks and benchmarks.
file(GLOB VALIDATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# An area with no sources yet is an interface library, so the rest still configures.
if(VALIDATION_SOURCES)
  add_library(granshock_validation STATIC ${VALIDATION_SOURCES})
  set(vis PUBLIC)
else()
  add_library(granshock_validation INTERFACE)
  set(vis INTERFACE)
endif()
target_link_libraries(granshock_validation ${vis} granshock_md granshock_continuum granshock_shock nlohmann_json::nlohmann_json)
