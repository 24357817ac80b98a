// Free edges (relaxFree, knitsim/mechanics/free_boundary.hpp): the cost of one energy and gradient
// evaluation of a free jersey of 4 × 4, 8 × 8 and 16 × 16 loops, with its cast-on, bind-off and
// selvedge turns, one and two threads. The relaxation itself does not converge yet (see
// docs/validation.md, "Free edges"), so this is what a run of N iterations costs, about 1.3 N
// evaluations, and how that grows with the loops (the target: a free 16 × 16 jersey in 2 min).

#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <random>

#include "knitsim/mechanics/free_boundary.hpp"
#include "knitsim/mechanics/physical.hpp"
#include "knitsim/stitch/chart.hpp"

namespace {

using namespace knitsim;

const PhysicalRelaxation& jerseyRepeat() {
  static const PhysicalRelaxation repeat = [] {
    const LoopParameters loop;
    return relaxPhysical(StitchPattern(builtinPattern("jersey")), loop, loop.yarnDiameter);
  }();
  return repeat;
}

void BM_FreeJerseyEnergy(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const LoopParameters loop;
  mechanics::FreeFabricEnergy energy(StitchPattern(builtinPattern("jersey")), loop,
                                     loop.yarnDiameter, jerseyRepeat(), n, n, 4, 1e-3, 0.04,
                                     threads);
  // Off the tiled start by a little, as a state during the relaxation is.
  Eigen::VectorXd x = energy.startVariables();
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> jitter(-1e-5, 1e-5);
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] += jitter(rng);
  Eigen::VectorXd g;
  for (auto _ : state) benchmark::DoNotOptimize(energy.evaluate(x, g));
  state.counters["loops"] = n * n;
  state.counters["variables"] = energy.variables();
}
BENCHMARK(BM_FreeJerseyEnergy)
    ->ArgsProduct({{4, 8, 16}, {1, 2}})
    ->ArgNames({"n", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
