# libFuzzer targets (KNITSIM_BUILD_FUZZERS, clang++-14 only; docs/fuzzing.md). Each target sits in
# its own guarded block so that the blocks merge in any order.

# fuzz_knitout: the knitout reader, machine and chart. Their sources are compiled into the target
# with coverage instrumentation (whatever the core was built with); they need nothing else.
if(NOT TARGET fuzz_knitout)
  add_executable(fuzz_knitout fuzz_knitout.cpp
    ${PROJECT_SOURCE_DIR}/core/src/stitch/knitout/reader.cpp
    ${PROJECT_SOURCE_DIR}/core/src/stitch/knitout/machine.cpp
    ${PROJECT_SOURCE_DIR}/core/src/stitch/knitout/fabric_chart.cpp
    ${PROJECT_SOURCE_DIR}/core/src/stitch/knitout/stitch_chart.cpp
    ${PROJECT_SOURCE_DIR}/core/src/stitch/chart.cpp)
  target_compile_options(fuzz_knitout PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
  target_link_options(fuzz_knitout PRIVATE -fsanitize=fuzzer,address,undefined)
  target_include_directories(fuzz_knitout PRIVATE ${PROJECT_SOURCE_DIR}/core/include)
  target_compile_features(fuzz_knitout PRIVATE cxx_std_20)
endif()

# libFuzzer targets, built only with -DKNITSIM_BUILD_FUZZERS=ON and clang (the top-level
# CMakeLists adds the sanitizer and coverage flags to every target). docs/fuzzing.md runs them.
add_library(knitsim_fuzz_support INTERFACE)
target_include_directories(knitsim_fuzz_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_options(knitsim_fuzz_support INTERFACE -fsanitize=fuzzer)

# The spec-file reader: the text of --spec FILE.
add_executable(knitsim_fuzz_spec fuzz_spec.cpp)
target_link_libraries(knitsim_fuzz_spec PRIVATE knitsim::core knitsim_fuzz_support)

# The chart readers: stitch charts, digit colour charts and PNG colour charts.
add_executable(knitsim_fuzz_chart fuzz_chart.cpp)
target_link_libraries(knitsim_fuzz_chart PRIVATE knitsim::core knitsim_fuzz_support)

# The command line, through the tool's own parsing (no processes spawned).
add_executable(knitsim_fuzz_cli fuzz_cli.cpp)
target_link_libraries(knitsim_fuzz_cli PRIVATE knitsim_cli_core knitsim_fuzz_support)

# The constants files of --constants FILE.json and the sweep axes of --sweep.
add_executable(knitsim_fuzz_constants fuzz_constants.cpp)
target_link_libraries(knitsim_fuzz_constants PRIVATE knitsim::core knitsim_fuzz_support)
