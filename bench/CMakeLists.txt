# Google Benchmark programs: run by hand (docs/performance.md), never by ctest.
find_package(benchmark REQUIRED)
add_executable(knitsim_bench bench_main.cpp bench_curves.cpp)
target_link_libraries(knitsim_bench PRIVATE knitsim::core benchmark::benchmark knitsim::warnings)

# The viewer's live edit, in a window: run as `xvfb-run -a build-bench/bin/knitsim_bench_viewer`.
add_executable(knitsim_bench_viewer bench_viewer.cpp)
target_link_libraries(knitsim_bench_viewer PRIVATE knitsim::viewer benchmark::benchmark_main
                      knitsim::warnings)
