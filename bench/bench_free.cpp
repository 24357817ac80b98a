// Free edges (relaxFree, knitsim/mechanics/free_boundary.hpp): the cost of one energy and gradient
// evaluation of a free jersey of 4 × 4, 8 × 8 and 16 × 16 loops, with its cast-on, bind-off and
// selvedge turns, one and two threads; of one Newton iteration's Hessian (the projected one,
// assembled) and its LDLᵀ factorisation; and a whole relaxation of a held 4 × 4 jersey, which
// converges (see docs/validation.md, "Free edges"; the target: a free 16 × 16 jersey in 2 min).

#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <Eigen/SparseCholesky>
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

// One Newton iteration's linear algebra: the projected Hessian assembled, shifted by the
// smallest damping and factorised (Eigen's SimplicialLDLT, AMD ordering).
void BM_FreeJerseyHessian(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const bool factorise = state.range(1) != 0;
  const LoopParameters loop;
  mechanics::FreeFabricEnergy energy(StitchPattern(builtinPattern("jersey")), loop,
                                     loop.yarnDiameter, jerseyRepeat(), n, n);
  Eigen::VectorXd x = energy.startVariables();
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> jitter(-1e-5, 1e-5);
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] += jitter(rng);
  Eigen::SparseMatrix<double> shift(x.size(), x.size());
  shift.setIdentity();
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
  for (auto _ : state) {
    const Eigen::SparseMatrix<double> h = energy.hessian(x, true);
    if (factorise) solver.compute(h + 1e-8 * shift);
    benchmark::DoNotOptimize(h.nonZeros());
  }
  state.counters["variables"] = energy.variables();
}
BENCHMARK(BM_FreeJerseyHessian)
    ->ArgsProduct({{4, 8, 16}, {0, 1}})
    ->ArgNames({"n", "factorise"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// A whole relaxation of a held 4 × 4 jersey (LBFGS, then Newton; the repeat's periodic
// relaxation included).
void BM_FreeJerseyRelax(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const LoopParameters loop;
  const StitchPattern jersey(builtinPattern("jersey"));
  FreeRelaxOptions options;
  options.throwOnFailure = false;
  for (auto _ : state) {
    const FreeRelaxation r = relaxFree(jersey, loop, loop.yarnDiameter, std::nullopt, n, n, options);
    state.counters["iterations"] = r.iterations;
    state.counters["converged"] = r.converged ? 1 : 0;
  }
}
BENCHMARK(BM_FreeJerseyRelax)->Arg(4)->ArgName("n")->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
