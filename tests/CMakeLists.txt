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

  # The same way, two more fuzzers (see the top of each harness): the MD checkpoint reader through the
  # real resume path (md::simulate of a tiny scene), and the profile-file reader through structured HDF5
  # edits of a good file. Both need MPI's and HDF5's compile and link flags, found above for the project.
  set(FUZZ_FLAGS -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
      "-DGRANSHOCK_VERSION=\"${PROJECT_VERSION}\"" -I${CMAKE_SOURCE_DIR})
  set(FUZZ_MPI_FLAGS ${MPI_CXX_COMPILE_OPTIONS})
  foreach(d ${MPI_CXX_COMPILE_DEFINITIONS})
    list(APPEND FUZZ_MPI_FLAGS -D${d})
  endforeach()
  foreach(d ${MPI_CXX_INCLUDE_DIRS})
    list(APPEND FUZZ_MPI_FLAGS -I${d})
  endforeach()
  file(GLOB FUZZ_SHOCK_HEADERS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/shock/*.hpp)

  # fuzz_checkpoint: md/*.cpp and the shock sources md needs. pair_screen.cpp's AVX2/AVX-512 kernels use
  # per-function target attributes, which clang honours; their optimize("fp-contract=off") is GCC's, so
  # the whole fuzzer is built with -ffp-contract=off to keep the kernels' rounding.
  set(FUZZ_CKPT_BIN ${CMAKE_CURRENT_BINARY_DIR}/fuzz_checkpoint)
  file(GLOB FUZZ_MD_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/md/*.cpp)
  file(GLOB FUZZ_MD_HEADERS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/md/*.hpp)
  set(FUZZ_CKPT_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_checkpoint.cpp ${FUZZ_MD_SOURCES}
      ${CMAKE_SOURCE_DIR}/shock/scene.cpp ${CMAKE_SOURCE_DIR}/shock/toml_reader.cpp ${CMAKE_SOURCE_DIR}/shock/output_file.cpp
      ${CMAKE_SOURCE_DIR}/shock/profile.cpp ${CMAKE_BINARY_DIR}/shock/embedded_scenes.cpp)
  add_custom_command(
    OUTPUT ${FUZZ_CKPT_BIN}
    COMMAND ${CLANGXX} ${FUZZ_FLAGS} -ffp-contract=off -Wno-unknown-attributes -Wno-unknown-warning-option ${FUZZ_MPI_FLAGS}
            ${FUZZ_CKPT_SOURCES} -lfmt ${MPI_CXX_LIBRARIES} -o ${FUZZ_CKPT_BIN}
    DEPENDS ${FUZZ_CKPT_SOURCES} ${FUZZ_MD_HEADERS} ${FUZZ_SHOCK_HEADERS}
    COMMENT "Building the checkpoint fuzzer with clang (libFuzzer + ASan + UBSan)"
    VERBATIM)
  add_custom_target(fuzz_checkpoint_target ALL DEPENDS ${FUZZ_CKPT_BIN})
  add_dependencies(fuzz_checkpoint_target granshock_shock) # the generated embedded_scenes.cpp
  add_test(NAME fuzz_checkpoint_short
    COMMAND ${CMAKE_SOURCE_DIR}/scripts/fuzz.sh 20 ${FUZZ_CKPT_BIN} ${CMAKE_CURRENT_BINARY_DIR}/fuzz_scratch_checkpoint
            ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus_checkpoint 16384)
  set_tests_properties(fuzz_checkpoint_short PROPERTIES TIMEOUT 120)
  # The kept checkpoints must still resume: a change of the state layout or of effective_toml makes
  # them stale (rejected at once, fuzzing nothing deep); scripts/fuzz-checkpoint-corpus.sh remakes them.
  # (Given files, libFuzzer runs each once and stops; without any it would fuzz, hence the guard.)
  file(GLOB FUZZ_CKPT_SEEDS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus_checkpoint/ckpt-*)
  if(FUZZ_CKPT_SEEDS)
    add_test(NAME fuzz_checkpoint_seeds COMMAND ${FUZZ_CKPT_BIN} ${FUZZ_CKPT_SEEDS})
    set_tests_properties(fuzz_checkpoint_seeds PROPERTIES TIMEOUT 120 ENVIRONMENT GRANSHOCK_FUZZ_SEEDS_MUST_RESUME=1)
  endif()

  # fuzz_profile: the profile reader and writer, the scene reader (the report parses the stored scene).
  set(FUZZ_PROFILE_BIN ${CMAKE_CURRENT_BINARY_DIR}/fuzz_profile)
  set(FUZZ_PROFILE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_profile.cpp ${CMAKE_SOURCE_DIR}/shock/profile_io.cpp ${CMAKE_SOURCE_DIR}/shock/hdf5_file.cpp
      ${CMAKE_SOURCE_DIR}/shock/output_file.cpp ${CMAKE_SOURCE_DIR}/shock/profile.cpp ${CMAKE_SOURCE_DIR}/shock/scene.cpp
      ${CMAKE_SOURCE_DIR}/shock/toml_reader.cpp ${CMAKE_BINARY_DIR}/shock/embedded_scenes.cpp)
  set(FUZZ_HDF5_FLAGS)
  foreach(d ${HDF5_INCLUDE_DIRS})
    list(APPEND FUZZ_HDF5_FLAGS -I${d})
  endforeach()
  add_custom_command(
    OUTPUT ${FUZZ_PROFILE_BIN}
    COMMAND ${CLANGXX} ${FUZZ_FLAGS} ${FUZZ_HDF5_FLAGS} ${FUZZ_MPI_FLAGS} ${FUZZ_PROFILE_SOURCES}
            ${HDF5_LINK_LIBRARIES} ${HDF5_HL_LIBRARY} -lfmt ${MPI_CXX_LIBRARIES} -o ${FUZZ_PROFILE_BIN}
    DEPENDS ${FUZZ_PROFILE_SOURCES} ${FUZZ_SHOCK_HEADERS}
    COMMENT "Building the profile-file fuzzer with clang (libFuzzer + ASan + UBSan)"
    VERBATIM)
  add_custom_target(fuzz_profile_target ALL DEPENDS ${FUZZ_PROFILE_BIN})
  add_dependencies(fuzz_profile_target granshock_shock)
  add_test(NAME fuzz_profile_short
    COMMAND ${CMAKE_SOURCE_DIR}/scripts/fuzz.sh 20 ${FUZZ_PROFILE_BIN} ${CMAKE_CURRENT_BINARY_DIR}/fuzz_scratch_profile
            ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus_profile 4096)
  set_tests_properties(fuzz_profile_short PROPERTIES TIMEOUT 120)
else()
  message(WARNING "clang++ not found: the fuzzers are not built (scripts/setup.sh installs clang)")
endif()

# Regression check of fresh short runs of the default scenes against the reference files in
# validation/reference (regenerated by scripts/references.sh regen; see docs/manual.md).
add_test(NAME regression_references
  COMMAND ${CMAKE_SOURCE_DIR}/scripts/references.sh check $<TARGET_FILE:granshock>)
set_tests_properties(regression_references PROPERTIES TIMEOUT 300)

# The reliability probes (tests/reliability/): hostile output paths, signals to the main job and the
# engines, damaged profile files and reports, each asserting the contract (one error line, exit code 2
# for bad input, nothing outside the named outputs touched, nothing half-written left).
# Probes still being written are registered once their script exists (re-run cmake then).
foreach(probe outputs signals profiles scenes cli)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/reliability/${probe}.sh)
    add_test(NAME reliability_${probe}
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/reliability/${probe}.sh $<TARGET_FILE:granshock>)
    set_tests_properties(reliability_${probe} PROPERTIES TIMEOUT 300)
  endif()
endforeach()

# The installed layout works on its own (binary, report scripts found beside it, scenes, examples).
add_test(NAME install_layout COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(install_layout PROPERTIES TIMEOUT 120)

# The Python reader of profile files (python/granshock), tested with pytest against the binary's files
# and `granshock compare`'s numbers.
add_test(NAME python_profile_reader
  COMMAND ${CMAKE_SOURCE_DIR}/tests/python/run.sh $<TARGET_FILE:granshock>)
set_tests_properties(python_profile_reader PROPERTIES TIMEOUT 300)

# A tiny sweep exported as a Snakemake workflow and run by `snakemake -j 2` gives the table of `granshock
# sweep` itself; skipped (exit 77) only when snakemake is not installed (scripts/setup.sh installs it).
add_test(NAME snakemake_sweep
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/snakemake_sweep_test.sh $<TARGET_FILE:granshock> ${CMAKE_SOURCE_DIR})
set_tests_properties(snakemake_sweep PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)

# docs/scene-keys.md is the schema's own text (granshock scene --keys-markdown): regenerate it with that
# command when a key changes.
add_test(NAME docs_scene_keys
  COMMAND bash -c "\"$1\" scene --keys-markdown | diff -u \"$2\" - && echo 'docs/scene-keys.md matches the schema'"
          docs_scene_keys $<TARGET_FILE:granshock> ${CMAKE_SOURCE_DIR}/docs/scene-keys.md)
