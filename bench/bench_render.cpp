// A headless render of an n × n fabric at 1280 × 720 with 8× MSAA and the default level of detail
// (about 3 pixels a facet), on whatever EGL offers: Mesa's llvmpipe on a machine without a GPU.
// One context for all sizes; the time is the whole render (sweep, occlusion, upload, draw, read
// back), as knitsim render spends it less the PNG.

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <memory>

#include "bench_support.hpp"
#include "knitsim/render/offscreen.hpp"

namespace {

using namespace knitsim;

render::OffscreenRenderer& renderer() {
  // Surfaceless Mesa unless the caller chose otherwise (a GPU's EGL device, say).
  setenv("EGL_PLATFORM", "surfaceless", 0);
  static render::OffscreenRenderer shared;
  return shared;
}

void BM_Render(benchmark::State& state) {
  FabricSpec spec;
  spec.courses = spec.wales = static_cast<int>(state.range(0));
  const Fabric fabric(spec);
  render::RenderOptions options;
  render::OffscreenRenderer& r = renderer();
  double sceneSeconds = 0.0;
  double drawSeconds = 0.0;
  render::Rendering last;
  bench::resetPeakResident();
  for (auto _ : state) {
    last = r.render(fabric, options);
    sceneSeconds += last.sceneSeconds;
    drawSeconds += last.drawSeconds;
    benchmark::DoNotOptimize(last.image.rgba.data());
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["loops"] = static_cast<double>(fabric.loopCount());
  state.counters["scene_s"] = sceneSeconds / n;
  state.counters["draw_s"] = drawSeconds / n;
  state.counters["triangles"] = static_cast<double>(last.statistics.triangles);
  state.counters["rings"] = last.sweep.samplesPerLoop;
  state.counters["sides"] = last.sweep.sides;
  bench::reportPeakResident(state);
  state.SetLabel(r.contextDescription());
}
BENCHMARK(BM_Render)->Arg(10)->Arg(20)->Arg(100)->Arg(400)->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_Render)->Arg(1000)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
