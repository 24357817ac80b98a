#pragma once
// What the CLI shows while a fabric relaxes: on a terminal, one line that is redrawn
// ("relaxing (physical): stage 7, radius 93 % of d, 4 210 iterations, 12 s") once the
// relaxation has taken a second, and erased at the end; with -v, one line on stderr per round of
// the solver with the energy, the gradient norm against its tolerance and the worst stretch, so a
// long or failing relaxation shows how far it got. Pipes and short relaxations stay quiet.

#include <chrono>
#include <cstdio>
#include <mutex>
#include <optional>

#include "knitsim/mechanics/relax_progress.hpp"
#include "terminal_ticker.hpp"

namespace knitsim::cli {

class RelaxReport {
 public:
  explicit RelaxReport(bool verbose)
      : verbose_(verbose), ticker_(std::chrono::milliseconds(250), [this] { tick(); }),
        scope_([this](const RelaxProgress& p) { update(p); }) {}
  RelaxReport(const RelaxReport&) = delete;
  RelaxReport& operator=(const RelaxReport&) = delete;
  ~RelaxReport() {
    ticker_.stop();
    const std::lock_guard lock(mutex_);
    erase();
  }

 private:
  void update(const RelaxProgress& p) {
    const std::lock_guard lock(mutex_);
    latest_ = p;
    latestAt_ = std::chrono::steady_clock::now();
    if (!verbose_) return;
    erase();
    std::fprintf(stderr,
                 "knitsim: relax %s: stage %d%s, radius %.3f of d, %d/%d iterations, energy %.6g, "
                 "gradient %.3g (tolerance %.3g), stretch %.2g, %.1f s\n",
                 p.method.c_str(), p.stage, p.finalStage ? " (final)" : "", p.radiusFraction,
                 p.iterations, p.maxIterations, p.energy, p.gradientNorm, p.gradientTolerance,
                 p.maxStretch, p.seconds);
    std::fflush(stderr);
  }

  // With the mutex held.
  void erase() {
    if (width_ == 0) return;
    std::fprintf(stderr, "\r%*s\r", width_, "");
    std::fflush(stderr);
    width_ = 0;
  }

  void tick() {
    const std::lock_guard lock(mutex_);
    if (!latest_) return;
    // The time goes on between reports (a free relaxation's rounds take minutes): the report's
    // seconds plus those since it came.
    const double seconds =
        latest_->seconds + std::chrono::duration<double>(std::chrono::steady_clock::now() - latestAt_).count();
    if (seconds < 1.0) return;
    const RelaxProgress& p = *latest_;
    erase();
    width_ = std::fprintf(stderr, "\rrelaxing (%s): stage %d%s, radius %.0f %% of d, %d iterations, %.0f s",
                          p.method.c_str(), p.stage, p.finalStage ? " (final)" : "",
                          100.0 * p.radiusFraction, p.iterations, seconds);
    std::fflush(stderr);
  }

  bool verbose_;
  std::mutex mutex_;  // latest_ and the terminal line, shared by the ticker and the relaxation
  std::optional<RelaxProgress> latest_;
  std::chrono::steady_clock::time_point latestAt_;  // when latest_ came
  int width_ = 0;  // of the terminal line drawn, 0 when none is
  TerminalTicker ticker_;
  ScopedRelaxProgress scope_;  // last: opened once the rest is ready, closed first
};

}  // namespace knitsim::cli
