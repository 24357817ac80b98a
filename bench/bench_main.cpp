// One benchmark binary; every figure in docs/performance.md comes from a run of it, and the
// memcpy benchmark in the same run gives the machine's bandwidth to compare against.

#include <benchmark/benchmark.h>

#include <cstring>
#include <vector>

namespace {

void BM_Memcpy(benchmark::State& state) {
  const auto bytes = static_cast<size_t>(state.range(0));
  std::vector<char> src(bytes, 1);
  std::vector<char> dst(bytes);
  for (auto _ : state) {
    std::memcpy(dst.data(), src.data(), bytes);
    benchmark::DoNotOptimize(dst.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * state.range(0));
}
BENCHMARK(BM_Memcpy)->Arg(64 << 20);

}  // namespace

BENCHMARK_MAIN();
