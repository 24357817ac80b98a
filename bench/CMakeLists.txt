# Google Benchmark programs: run by hand (docs/performance.md), never by ctest.
find_package(benchmark REQUIRED)
add_executable(knitsim_bench bench_main.cpp bench_curves.cpp)
target_link_libraries(knitsim_bench PRIVATE knitsim::core benchmark::benchmark knitsim::warnings)
# Sweep, export and headless render (EGL: llvmpipe without a GPU); docs/performance.md.
target_sources(knitsim_bench PRIVATE bench_sweep.cpp bench_export.cpp bench_render.cpp bench_patterns.cpp)
target_link_libraries(knitsim_bench PRIVATE knitsim::render)
# Fabric engineering: sweeps and plans without geometry (docs/engineering.md).
target_sources(knitsim_bench PRIVATE bench_engineering.cpp)
# The physical relaxation (docs/performance.md): jersey, ribs and a 4 × 4-cell repeat.
target_sources(knitsim_bench PRIVATE bench_mechanics.cpp)
# Free edges: the free fabric's energy evaluation (docs/performance.md).
target_sources(knitsim_bench PRIVATE bench_free.cpp)

# The viewer's live edit, in a window: run as `xvfb-run -a build-bench/bin/knitsim_bench_viewer`.
add_executable(knitsim_bench_viewer bench_viewer.cpp)
target_link_libraries(knitsim_bench_viewer PRIVATE knitsim::viewer benchmark::benchmark_main
                      knitsim::warnings)
