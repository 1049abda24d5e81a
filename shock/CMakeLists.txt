# What the engines share: the scene, the profile data model and its HDF5 files, shock diagnostics.
# Embedded default scenes: every scenes/*.toml becomes a string in the executable.
file(GLOB GRANSHOCK_SCENE_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenes/*.toml)
set(EMBEDDED_CPP ${CMAKE_CURRENT_BINARY_DIR}/embedded_scenes.cpp)
add_custom_command(
  OUTPUT ${EMBEDDED_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${EMBEDDED_CPP} -DDIR=${CMAKE_CURRENT_SOURCE_DIR}/scenes
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_scenes.cmake
  DEPENDS ${GRANSHOCK_SCENE_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_scenes.cmake
  COMMENT "Embedding default scenes")

file(GLOB SHOCK_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(granshock_shock STATIC ${SHOCK_SOURCES} ${EMBEDDED_CPP})
target_compile_definitions(granshock_shock PUBLIC GRANSHOCK_VERSION="${PROJECT_VERSION}")
target_link_libraries(granshock_shock PUBLIC granshock_physics fmt::fmt PkgConfig::HDF5 ${HDF5_HL_LIBRARY} MPI::MPI_CXX)
