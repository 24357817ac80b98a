// Stitch patterns against plain jersey at one size, 200 × 200 loops at the default sweep: export
// (flattened PLY and GLB to a file in /dev/shm, PLY into a stream that discards the bytes) and the
// headless render. Each pattern's cost over jersey's is the ratio of two rows of one run
// (docs/performance.md, "Stitch patterns"); run them together:
//   build-bench/bin/knitsim_bench --benchmark_filter='BM_ExportPattern|BM_RenderPattern'

#include <unistd.h>

#include <benchmark/benchmark.h>

#include <array>
#include <cstdlib>
#include <filesystem>
#include <ostream>
#include <streambuf>
#include <string>

#include "bench_support.hpp"
#include "knitsim/io/export.hpp"
#include "knitsim/render/offscreen.hpp"

namespace {

using namespace knitsim;
namespace fs = std::filesystem;

constexpr std::array<const char*, 3> kPatterns = {"jersey", "rib-1x1", "cross-miss"};
constexpr int kSize = 200;

Fabric patternFabric(std::int64_t pattern) {
  FabricSpec spec;
  spec.courses = spec.wales = kSize;
  spec.pattern = builtinPattern(kPatterns[static_cast<std::size_t>(pattern)]);
  spec.patternName = kPatterns[static_cast<std::size_t>(pattern)];
  return Fabric(spec);
}

enum Target { kPlyFile, kGlbFile, kPlyDiscarded };

// args: pattern (0 jersey, 1 rib-1x1, 2 cross-miss), target (0 PLY file, 1 GLB file, 2 PLY
// discarded). The fabric is built once, outside the timing.
void BM_ExportPattern(benchmark::State& state) {
  const Fabric fabric = patternFabric(state.range(0));
  const auto target = static_cast<Target>(state.range(1));
  const SweepOptions options;
  const fs::path path = fs::path("/dev/shm") /
                        ("knitsim_bench_pattern_" + std::to_string(::getpid()) +
                         (target == kGlbFile ? ".glb" : ".ply"));
  double bytes = 0.0;
  bench::resetPeakResident();
  for (auto _ : state) {
    if (target == kPlyDiscarded) {
      bench::DiscardingBuffer sink;
      std::ostream out(&sink);
      writeFabric(out, fabric, options, MeshFormat::Ply);
      bytes = static_cast<double>(sink.count());
      continue;
    }
    exportFabric(fabric, options, path);
    state.PauseTiming();
    bytes = static_cast<double>(fs::file_size(path));
    fs::remove(path);
    state.ResumeTiming();
  }
  state.SetBytesProcessed(static_cast<int64_t>(bytes) * static_cast<int64_t>(state.iterations()));
  state.counters["loops"] = static_cast<double>(fabric.loopCount());
  state.SetLabel(std::string(kPatterns[static_cast<std::size_t>(state.range(0))]) +
                 (target == kPlyFile ? " ply" : target == kGlbFile ? " glb" : " ply-discarded"));
  bench::reportPeakResident(state);
}
// Interleaved (jersey, rib, cross-miss for one target, then the next), so the rows compared sit
// close together in time on a shared machine.
BENCHMARK(BM_ExportPattern)
    ->ArgsProduct({{0, 1, 2}, {kPlyDiscarded, kPlyFile, kGlbFile}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

render::OffscreenRenderer& renderer() {
  setenv("EGL_PLATFORM", "surfaceless", 0);
  static render::OffscreenRenderer shared;
  return shared;
}

// args: pattern. The whole render at 1280 × 720 (sweep, occlusion, upload, draw, read back).
void BM_RenderPattern(benchmark::State& state) {
  const Fabric fabric = patternFabric(state.range(0));
  const render::RenderOptions options;
  render::OffscreenRenderer& r = renderer();
  render::Rendering last;
  for (auto _ : state) {
    last = r.render(fabric, options);
    benchmark::DoNotOptimize(last.image.rgba.data());
  }
  state.counters["triangles"] = static_cast<double>(last.statistics.triangles);
  state.SetLabel(kPatterns[static_cast<std::size_t>(state.range(0))]);
}
BENCHMARK(BM_RenderPattern)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
