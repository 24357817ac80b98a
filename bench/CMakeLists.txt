# Google Benchmark programs: run by hand (docs/performance.md), never by ctest.
find_package(benchmark REQUIRED)
add_executable(knitsim_bench bench_main.cpp bench_curves.cpp)
target_link_libraries(knitsim_bench PRIVATE knitsim::core benchmark::benchmark knitsim::warnings)
