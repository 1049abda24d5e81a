# GoogleTest suites, one executable per area: tests/<area>_*.cpp -> <area>_tests.
include(GoogleTest)
set(area_libs_shock granshock_shock)
set(area_libs_md granshock_md)
set(area_libs_continuum granshock_continuum)
set(area_libs_validation granshock_validation)
set(area_libs_cli granshock_validation)
foreach(area shock md continuum validation cli)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}_*.cpp)
  if(sources)
    add_executable(${area}_tests ${sources})
    target_link_libraries(${area}_tests PRIVATE ${area_libs_${area}} GTest::gtest_main)
    target_compile_definitions(${area}_tests PRIVATE GRANSHOCK_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
      GRANSHOCK_BINARY="$<TARGET_FILE:granshock>")
    if(area STREQUAL "cli")
      add_dependencies(${area}_tests granshock)
    endif()
    gtest_discover_tests(${area}_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endif()
endforeach()

# The scene-reader fuzzer: libFuzzer needs clang, so it is compiled by clang++ directly (the project
# itself builds with the default C++ compiler), with address and undefined-behaviour sanitizers.
find_program(CLANGXX NAMES clang++ clang++-14)
if(CLANGXX)
  set(FUZZ_BIN ${CMAKE_CURRENT_BINARY_DIR}/fuzz_scene)
  set(FUZZ_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_scene.cpp ${CMAKE_SOURCE_DIR}/shock/scene.cpp ${CMAKE_SOURCE_DIR}/shock/toml_reader.cpp
      ${CMAKE_BINARY_DIR}/shock/embedded_scenes.cpp)
  add_custom_command(
    OUTPUT ${FUZZ_BIN}
    COMMAND ${CLANGXX} -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
            "-DGRANSHOCK_VERSION=\"${PROJECT_VERSION}\"" -I${CMAKE_SOURCE_DIR} ${FUZZ_SOURCES} -lfmt -o ${FUZZ_BIN}
    DEPENDS ${FUZZ_SOURCES} ${CMAKE_SOURCE_DIR}/shock/scene.hpp ${CMAKE_SOURCE_DIR}/shock/toml_reader.hpp ${CMAKE_SOURCE_DIR}/shock/errors.hpp
    COMMENT "Building the scene fuzzer with clang (libFuzzer + ASan + UBSan)"
    VERBATIM)
  add_custom_target(fuzz_scene_target ALL DEPENDS ${FUZZ_BIN})
  add_dependencies(fuzz_scene_target granshock_shock) # the generated embedded_scenes.cpp
  # A short run is part of the tests: new inputs go to a scratch corpus, the kept corpus is read only.
  add_test(NAME fuzz_scene_short
    COMMAND ${CMAKE_SOURCE_DIR}/scripts/fuzz.sh 20 ${FUZZ_BIN} ${CMAKE_CURRENT_BINARY_DIR}/fuzz_scratch)
  set_tests_properties(fuzz_scene_short PROPERTIES TIMEOUT 120)
else()
  message(WARNING "clang++ not found: the scene fuzzer is not built (scripts/setup.sh installs clang)")
endif()
