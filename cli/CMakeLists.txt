# The granshock command: one executable, one source file per subcommand.
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(granshock ${CLI_SOURCES})
target_link_libraries(granshock PRIVATE granshock_validation granshock_md granshock_continuum granshock_shock CLI11::CLI11)
# Where the report scripts live, so an installed-in-place build finds them.
target_compile_definitions(granshock PRIVATE GRANSHOCK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
