// The viewer's live edit: a loop parameter changes, the fabric, the loop mesh and the instances
// are rebuilt and uploaded, and one frame is drawn. Needs a display: run under xvfb-run.

#include <benchmark/benchmark.h>

#include "knitsim/viewer/viewer.hpp"

namespace {

using namespace knitsim;

void BM_ViewerParameterChange(benchmark::State& state) {
  viewer::ViewerOptions options;
  options.width = 1280;
  options.height = 720;
  options.showPanel = false;
  options.spec.courses = options.spec.wales = static_cast<int>(state.range(0));
  viewer::Viewer window(options);
  FabricSpec spec = options.spec;
  double rebuildMs = 0.0;
  for (auto _ : state) {
    spec.loop.loopHeight += 1e-4;  // what one step of the H slider does
    window.applySpec(spec);
    window.renderFrame();
    rebuildMs += window.lastRebuild().totalMs();
  }
  state.counters["loops"] = static_cast<double>(window.fabric().loopCount());
  state.counters["rebuild_ms"] = rebuildMs / static_cast<double>(state.iterations());
}
BENCHMARK(BM_ViewerParameterChange)->Arg(10)->Arg(100)->Arg(300)->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
