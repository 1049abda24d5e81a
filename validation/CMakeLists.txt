# Comparisons, reports, regression checks and benchmarks.
file(GLOB VALIDATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# An area with no sources yet is an interface library, so the rest still configures.
if(VALIDATION_SOURCES)
  add_library(granshock_validation STATIC ${VALIDATION_SOURCES})
  # The report's page is drawn by this script (overridable by $GRANSHOCK_REPORT_SCRIPT).
  target_compile_definitions(granshock_validation PRIVATE
    GRANSHOCK_REPORT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/report/make_report.py")
  set(vis PUBLIC)
else()
  add_library(granshock_validation INTERFACE)
  set(vis INTERFACE)
endif()
target_link_libraries(granshock_validation ${vis} granshock_md granshock_continuum granshock_shock nlohmann_json::nlohmann_json)

# Kernel benchmarks (Google Benchmark), one executable per kernel: kernels/<name>_bench.cpp.
file(GLOB KERNEL_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/kernels/*_bench.cpp)
foreach(src ${KERNEL_BENCHES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/kernels)
  target_link_libraries(${name} PRIVATE granshock_continuum benchmark::benchmark)
endforeach()
