find_package(GTest REQUIRED)
find_package(assimp REQUIRED)
include(GoogleTest)

# Library tests: link the core only.
add_executable(knitsim_core_tests
  test_nurbs.cpp
  test_interpolation.cpp
  test_loop_model.cpp
  test_fabric.cpp
  test_spec.cpp
)
target_link_libraries(knitsim_core_tests PRIVATE knitsim::core GTest::gtest_main knitsim::warnings)
gtest_discover_tests(knitsim_core_tests DISCOVERY_TIMEOUT 60)

# Stitch structures: charts, colour charts, the stitch pattern and the geometry's conventions.
add_executable(knitsim_pattern_tests test_patterns.cpp)
target_link_libraries(knitsim_pattern_tests PRIVATE knitsim::core GTest::gtest_main knitsim::warnings)
target_compile_definitions(knitsim_pattern_tests PRIVATE KNITSIM_EXE="$<TARGET_FILE:knitsim>")
add_dependencies(knitsim_pattern_tests knitsim)
gtest_discover_tests(knitsim_pattern_tests DISCOVERY_TIMEOUT 60)

# Yarn surfaces: cross-sections, rotation-minimising frames, tube and sphere-chain sweeps.
add_executable(knitsim_sweep_tests test_sweep.cpp test_sweep_cli.cpp
  ${PROJECT_SOURCE_DIR}/apps/knitsim/sweep_options.cpp)
target_include_directories(knitsim_sweep_tests PRIVATE ${PROJECT_SOURCE_DIR}/apps/knitsim)
target_link_libraries(knitsim_sweep_tests PRIVATE
  knitsim::core CLI11::CLI11 GTest::gtest_main knitsim::warnings)
gtest_discover_tests(knitsim_sweep_tests DISCOVERY_TIMEOUT 60)

# Plied and twisted yarns: the yarn-structure keys, ply layout and helices, ply tubes, and the
# keys and --detail ply through the CLI.
add_executable(knitsim_ply_tests test_ply.cpp)
target_link_libraries(knitsim_ply_tests PRIVATE knitsim::core GTest::gtest_main knitsim::warnings)
target_compile_definitions(knitsim_ply_tests PRIVATE KNITSIM_EXE="$<TARGET_FILE:knitsim>")
add_dependencies(knitsim_ply_tests knitsim)
gtest_discover_tests(knitsim_ply_tests DISCOVERY_TIMEOUT 60)

# Fibre detail: fibres on the ply surface, hairs, ribbons, rendered hairs and depth order on
# llvmpipe, glTF with TANGENT and sheen through the validator, BCC curves read back, bad input.
add_executable(knitsim_fibre_tests test_fibre.cpp)
target_link_libraries(knitsim_fibre_tests PRIVATE knitsim::render GTest::gtest_main knitsim::warnings)
target_compile_definitions(knitsim_fibre_tests PRIVATE
  KNITSIM_EXE="$<TARGET_FILE:knitsim>" KNITSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(knitsim_fibre_tests knitsim)
gtest_discover_tests(knitsim_fibre_tests DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "EGL_PLATFORM=surfaceless;LIBGL_ALWAYS_SOFTWARE=1;GALLIUM_DRIVER=llvmpipe")

# The CLI run as a process: outputs, exit codes and messages.
add_executable(knitsim_cli_tests test_cli.cpp)
target_link_libraries(knitsim_cli_tests PRIVATE knitsim::core GTest::gtest_main knitsim::warnings)
target_compile_definitions(knitsim_cli_tests PRIVATE
  KNITSIM_EXE="$<TARGET_FILE:knitsim>")
add_dependencies(knitsim_cli_tests knitsim)
gtest_discover_tests(knitsim_cli_tests DISCOVERY_TIMEOUT 60)

# Fabric properties and physical validity: loop length, clearance, yarn counts, stitch length, and
# the analyze command run as a process.
add_executable(knitsim_analysis_tests test_analysis.cpp)
target_link_libraries(knitsim_analysis_tests PRIVATE knitsim::core GTest::gtest_main knitsim::warnings)
target_compile_definitions(knitsim_analysis_tests PRIVATE KNITSIM_EXE="$<TARGET_FILE:knitsim>")
add_dependencies(knitsim_analysis_tests knitsim)
gtest_discover_tests(knitsim_analysis_tests DISCOVERY_TIMEOUT 60)

# --relax: clearance, symmetry, continuity and crossing order of the relaxed loop, and the CLI.
add_executable(knitsim_relax_tests test_relax.cpp)
target_link_libraries(knitsim_relax_tests PRIVATE knitsim::core GTest::gtest_main knitsim::warnings)
target_compile_definitions(knitsim_relax_tests PRIVATE KNITSIM_EXE="$<TARGET_FILE:knitsim>")
add_dependencies(knitsim_relax_tests knitsim)
gtest_discover_tests(knitsim_relax_tests DISCOVERY_TIMEOUT 60)

# --relax=physical: gradients, convergence, clearance, length and crossings of the elastic-rod
# relaxation on jersey and the patterns, periodicity, and the CLI's bad input.
add_executable(knitsim_mechanics_tests test_mechanics.cpp)
target_link_libraries(knitsim_mechanics_tests PRIVATE knitsim::core GTest::gtest_main knitsim::warnings)
target_compile_definitions(knitsim_mechanics_tests PRIVATE KNITSIM_EXE="$<TARGET_FILE:knitsim>")
add_dependencies(knitsim_mechanics_tests knitsim)
gtest_discover_tests(knitsim_mechanics_tests DISCOVERY_TIMEOUT 60)

# A bare --relax on every built-in pattern: clearance, yarn per stitch, the crossing conventions
# of the relaxed fabric, and a truthful report.
add_executable(knitsim_mechanics_pattern_tests test_mechanics_patterns.cpp)
target_link_libraries(knitsim_mechanics_pattern_tests PRIVATE knitsim::core GTest::gtest_main knitsim::warnings)
gtest_discover_tests(knitsim_mechanics_pattern_tests DISCOVERY_TIMEOUT 60)

# --boundary free: the free fabric's energy (gradient, the tiled start at rest, threads), the edge
# loops holding the cast-on and bind-off yarns, and how a held jersey starts to curl.
add_executable(knitsim_free_boundary_tests test_free_boundary.cpp)
target_link_libraries(knitsim_free_boundary_tests PRIVATE knitsim::core GTest::gtest_main knitsim::warnings)
gtest_discover_tests(knitsim_free_boundary_tests DISCOVERY_TIMEOUT 60)
# A Fabric with free edges: relaxFree's paths in every consumer (curves, analysis, export read back
# by assimp, renders on llvmpipe, analyze --json), its curl and what it refuses.
add_executable(knitsim_free_fabric_tests test_free_fabric.cpp)
target_link_libraries(knitsim_free_fabric_tests PRIVATE
  knitsim::render assimp::assimp GTest::gtest_main knitsim::warnings)
target_compile_definitions(knitsim_free_fabric_tests PRIVATE KNITSIM_EXE="$<TARGET_FILE:knitsim>")
add_dependencies(knitsim_free_fabric_tests knitsim)
gtest_discover_tests(knitsim_free_fabric_tests DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "EGL_PLATFORM=surfaceless;LIBGL_ALWAYS_SOFTWARE=1;GALLIUM_DRIVER=llvmpipe")

# Mesh export: golden bytes, assimp read-back, the glTF-Validator (node, tools/gltf-validator) and
# the export command; writing files (test_io.cpp): symlinks, FIFOs, devices, full disks, signals.
add_executable(knitsim_export_tests test_export.cpp test_io.cpp test_manifold.cpp)
target_link_libraries(knitsim_export_tests PRIVATE
  knitsim::core assimp::assimp GTest::gtest_main knitsim::warnings)
target_compile_definitions(knitsim_export_tests PRIVATE
  KNITSIM_EXE="$<TARGET_FILE:knitsim>" KNITSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(knitsim_export_tests knitsim)
gtest_discover_tests(knitsim_export_tests DISCOVERY_TIMEOUT 60)

# Rendering: framing, instancing and occlusion on the CPU, then images rendered headless on Mesa's
# llvmpipe (no display, no GPU needed) measured for coverage, colours and depth order; and the
# render command.
add_executable(knitsim_render_tests test_render.cpp test_library_example.cpp test_yarn_render.cpp
               test_shadows.cpp)
target_link_libraries(knitsim_render_tests PRIVATE knitsim::render GTest::gtest_main knitsim::warnings)
target_compile_definitions(knitsim_render_tests PRIVATE KNITSIM_EXE="$<TARGET_FILE:knitsim>")
add_dependencies(knitsim_render_tests knitsim)
gtest_discover_tests(knitsim_render_tests DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "EGL_PLATFORM=surfaceless;LIBGL_ALWAYS_SOFTWARE=1;GALLIUM_DRIVER=llvmpipe")

# The viewer in a real window: one ctest entry that runs the whole executable under Xvfb, so CI
# needs no display of its own (xvfb is installed by scripts/install-deps.sh).
add_executable(knitsim_viewer_tests test_viewer.cpp)
target_link_libraries(knitsim_viewer_tests PRIVATE knitsim::viewer GTest::gtest_main knitsim::warnings)
target_compile_definitions(knitsim_viewer_tests PRIVATE KNITSIM_EXE="$<TARGET_FILE:knitsim>")
add_dependencies(knitsim_viewer_tests knitsim)
find_program(XVFB_RUN xvfb-run REQUIRED)
add_test(NAME viewer.under_xvfb
         COMMAND ${XVFB_RUN} -a -s "-screen 0 1280x800x24" $<TARGET_FILE:knitsim_viewer_tests>)
set_tests_properties(viewer.under_xvfb PROPERTIES TIMEOUT 300)

# Knitout: reader, V-bed machine, stitch graph, charts, writer round trips, the example programs
# in tests/data/knitout and the graph/chart/lint/knitout commands run as processes.
add_executable(knitsim_knitout_tests test_knitout.cpp)
target_link_libraries(knitsim_knitout_tests PRIVATE knitsim::core GTest::gtest_main knitsim::warnings)
target_compile_definitions(knitsim_knitout_tests PRIVATE
  KNITSIM_EXE="$<TARGET_FILE:knitsim>" KNITSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(knitsim_knitout_tests knitsim)
gtest_discover_tests(knitsim_knitout_tests DISCOVERY_TIMEOUT 60)
# Two-layer knitout fabrics: tubes from a generator and the interlock example, their geometry's
# invariants, glTF export (assimp, the glTF-Validator) and the fabric commands as processes.
add_executable(knitsim_knitout_layers_tests test_knitout_layers.cpp)
target_link_libraries(knitsim_knitout_layers_tests PRIVATE
  knitsim::core assimp::assimp GTest::gtest_main knitsim::warnings)
target_compile_definitions(knitsim_knitout_layers_tests PRIVATE
  KNITSIM_EXE="$<TARGET_FILE:knitsim>" KNITSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(knitsim_knitout_layers_tests knitsim)
gtest_discover_tests(knitsim_knitout_layers_tests DISCOVERY_TIMEOUT 60)
# A bare --relax on two-layer knitout bodies: the example programs and random tubes, interlocks
# and full ribs cleared, their lengths and crossings held; the commands on the relaxed yarns.
add_executable(knitsim_two_layer_relax_tests test_two_layer_relax.cpp)
target_link_libraries(knitsim_two_layer_relax_tests PRIVATE knitsim::core GTest::gtest_main knitsim::warnings)
target_compile_definitions(knitsim_two_layer_relax_tests PRIVATE
  KNITSIM_EXE="$<TARGET_FILE:knitsim>" KNITSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(knitsim_two_layer_relax_tests knitsim)
gtest_discover_tests(knitsim_two_layer_relax_tests DISCOVERY_TIMEOUT 60)
# Double-bed jacquard knitout programs from a generator: each carrier's yarn through its course on
# its beds' layers, in its colour, C², clear of the other yarns; the refused bodies.
add_executable(knitsim_knitout_jacquard_tests test_knitout_jacquard.cpp)
target_link_libraries(knitsim_knitout_jacquard_tests PRIVATE knitsim::core GTest::gtest_main knitsim::warnings)
target_compile_definitions(knitsim_knitout_jacquard_tests PRIVATE
  KNITSIM_EXE="$<TARGET_FILE:knitsim>" KNITSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(knitsim_knitout_jacquard_tests knitsim)
gtest_discover_tests(knitsim_knitout_jacquard_tests DISCOVERY_TIMEOUT 60)
# Loops knitout programs move to other needles: decreases, eyelets and cables, their crossing
# order, holes, C² yarns and clearance, from the example programs and seeded random swatches.
add_executable(knitsim_knitout_moves_tests test_knitout_moves.cpp)
target_link_libraries(knitsim_knitout_moves_tests PRIVATE knitsim::core GTest::gtest_main knitsim::warnings)
target_compile_definitions(knitsim_knitout_moves_tests PRIVATE KNITSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(knitsim_knitout_moves_tests DISCOVERY_TIMEOUT 60)
# Fabric engineering: machine, outputs per relaxation state, constants files, plan, sweeps, and the
# analyze --sweep and plan commands run as processes.
add_executable(knitsim_engineering_tests test_engineering.cpp)
target_link_libraries(knitsim_engineering_tests PRIVATE knitsim::core GTest::gtest_main knitsim::warnings)
target_compile_definitions(knitsim_engineering_tests PRIVATE KNITSIM_EXE="$<TARGET_FILE:knitsim>")
add_dependencies(knitsim_engineering_tests knitsim)
gtest_discover_tests(knitsim_engineering_tests DISCOVERY_TIMEOUT 60)
# Packaging, as a downstream user: install into a temporary prefix, build small projects against it
# with find_package(knitsim REQUIRED) (knitsim::core, then knitsim::render), list the install tree
# against docs/install.md, and build a core-only knitsim with every other part off.
# tests/consumer/run.cmake does each step.
set(KNITSIM_CONSUMER_TMP ${CMAKE_CURRENT_BINARY_DIR}/consumer-tmp)
# CXX_FLAGS: a sanitized knitsim (the asan preset) installs instrumented static libraries, which a
# consumer can only link with the same -fsanitize flags.
set(knitsim_consumer_common -DGENERATOR=${CMAKE_GENERATOR} -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}"
    -DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER} -DPREFIX=${KNITSIM_CONSUMER_TMP}/prefix)
set(knitsim_consumer_script ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
add_test(NAME package.install
  COMMAND ${CMAKE_COMMAND} ${knitsim_consumer_common} -DSTEP=install -DBUILD_DIR=${PROJECT_BINARY_DIR}
          -P ${knitsim_consumer_script})
set_tests_properties(package.install PROPERTIES FIXTURES_SETUP knitsim_installed)
add_test(NAME package.install_tree_matches_docs
  COMMAND ${CMAKE_COMMAND} ${knitsim_consumer_common} -DSTEP=tree
          -DDOC=${PROJECT_SOURCE_DIR}/docs/install.md -P ${knitsim_consumer_script})
add_test(NAME package.consumer_core
  COMMAND ${CMAKE_COMMAND} ${knitsim_consumer_common} -DSTEP=consumer
          -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer/core
          -DBINARY_DIR=${KNITSIM_CONSUMER_TMP}/consumer-core -DRUN=consumer_core
          -DRUN_ARGS=${KNITSIM_CONSUMER_TMP}/consumer-core.ply -P ${knitsim_consumer_script})
add_test(NAME package.consumer_render
  COMMAND ${CMAKE_COMMAND} ${knitsim_consumer_common} -DSTEP=consumer
          -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer/render
          -DBINARY_DIR=${KNITSIM_CONSUMER_TMP}/consumer-render -DRUN=consumer_render
          -P ${knitsim_consumer_script})
set_tests_properties(package.install_tree_matches_docs package.consumer_core
  package.consumer_render PROPERTIES FIXTURES_REQUIRED knitsim_installed)
set_tests_properties(package.consumer_render PROPERTIES
  ENVIRONMENT "EGL_PLATFORM=surfaceless;LIBGL_ALWAYS_SOFTWARE=1;GALLIUM_DRIVER=llvmpipe")
add_test(NAME package.core_only_build
  COMMAND ${CMAKE_COMMAND} -DGENERATOR=${CMAKE_GENERATOR} -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
          -DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER} -DSTEP=core-only
          -DPROJECT_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${KNITSIM_CONSUMER_TMP}/core-only
          -DPREFIX=${KNITSIM_CONSUMER_TMP}/core-only-prefix
          -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer/core -P ${knitsim_consumer_script})
set_tests_properties(package.core_only_build PROPERTIES TIMEOUT 900)
set_tests_properties(package.install package.install_tree_matches_docs package.consumer_core
  package.consumer_render package.core_only_build PROPERTIES LABELS package)

# The docs stand alone: no file outside the repository, no issue numbers, no missing paths.
add_test(NAME docs.stand_alone COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_docs.sh
         ${PROJECT_SOURCE_DIR})
# The Python module (python/): pytest with Debian's interpreter, against the CLI. Render tests
# draw on Mesa's llvmpipe like the C++ ones. Under a sanitizer build the module needs the ASan
# runtime loaded before the interpreter, and Python's own allocations would read as leaks.
if(TARGET knitsim_python)
  set(knitsim_pytest_env
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python"
    "KNITSIM_EXE=$<TARGET_FILE:knitsim>"
    "PYTHONDONTWRITEBYTECODE=1"
    "EGL_PLATFORM=surfaceless" "LIBGL_ALWAYS_SOFTWARE=1" "GALLIUM_DRIVER=llvmpipe")
  if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=[^ ]*address")
    # libstdc++ too: ASan finds the real __cxa_throw only in a library loaded before it runs.
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                    OUTPUT_VARIABLE knitsim_libasan OUTPUT_STRIP_TRAILING_WHITESPACE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so
                    OUTPUT_VARIABLE knitsim_libstdcxx OUTPUT_STRIP_TRAILING_WHITESPACE)
    list(APPEND knitsim_pytest_env "LD_PRELOAD=${knitsim_libasan} ${knitsim_libstdcxx}"
         "ASAN_OPTIONS=detect_leaks=0")
  endif()
  foreach(part module render)
    add_test(NAME python.${part}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                     ${CMAKE_CURRENT_SOURCE_DIR}/python/test_python_${part}.py)
    set_tests_properties(python.${part} PROPERTIES ENVIRONMENT "${knitsim_pytest_env}" TIMEOUT 900)
  endforeach()
  # The type stubs against the built module: every name, no extra ones.
  add_test(NAME python.stubs
           COMMAND ${Python3_EXECUTABLE} -m mypy.stubtest knitsim --allowlist
                   ${PROJECT_SOURCE_DIR}/python/stubtest-allowlist.txt)
  set_tests_properties(python.stubs PROPERTIES ENVIRONMENT "${knitsim_pytest_env}" TIMEOUT 600)
endif()

# The relaxation's progress reports, in the library and on the command line.
add_executable(knitsim_relax_progress_tests test_relax_progress.cpp)
target_link_libraries(knitsim_relax_progress_tests PRIVATE knitsim::core GTest::gtest_main knitsim::warnings)
target_compile_definitions(knitsim_relax_progress_tests PRIVATE KNITSIM_EXE="$<TARGET_FILE:knitsim>")
add_dependencies(knitsim_relax_progress_tests knitsim)
gtest_discover_tests(knitsim_relax_progress_tests DISCOVERY_TIMEOUT 60)
