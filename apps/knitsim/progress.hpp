#pragma once
// A progress line on the terminal: "\rexporting  45%" on stderr, only when stderr is a terminal
// and the job has already taken more than a second (short jobs and pipes stay quiet), and cleared
// when the job ends. A ticker thread (terminal_ticker.hpp) draws it, five times a second, so the
// line appears after a second even while the library is inside one long step (a render's draw)
// and reports nothing.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <string>

#include "knitsim/progress.hpp"
#include "terminal_ticker.hpp"

namespace knitsim::cli {

class TerminalProgress {
 public:
  //! `label` is the verb shown, e.g. "exporting".
  explicit TerminalProgress(std::string label)
      : label_(std::move(label)), start_(std::chrono::steady_clock::now()),
        ticker_(std::chrono::milliseconds(200), [this] { tick(); }) {}
  TerminalProgress(const TerminalProgress&) = delete;
  TerminalProgress& operator=(const TerminalProgress&) = delete;
  ~TerminalProgress() { clear(); }

  //! The callback to hand to the library; it refers to this object. Cheap: it stores a number.
  [[nodiscard]] ProgressCallback callback() {
    return [this](double fraction) { fraction_.store(std::clamp(fraction, 0.0, 1.0)); };
  }

  //! Stops the ticker and erases the line, if one was drawn.
  void clear() {
    ticker_.stop();
    if (drawn_) {
      std::fprintf(stderr, "\r%*s\r", static_cast<int>(label_.size()) + 5, "");
      std::fflush(stderr);
      drawn_ = false;
    }
  }

 private:
  void tick() {
    if (std::chrono::steady_clock::now() - start_ < std::chrono::seconds(1)) return;
    const int percent = static_cast<int>(fraction_.load() * 100.0);
    if (percent == shown_) return;
    shown_ = percent;
    drawn_ = true;
    std::fprintf(stderr, "\r%s %3d%%", label_.c_str(), percent);
    std::fflush(stderr);
  }

  std::string label_;
  std::chrono::steady_clock::time_point start_;
  std::atomic<double> fraction_{0.0};
  int shown_ = -1;      // the ticker's
  bool drawn_ = false;  // written by the ticker, read after stopping it
  TerminalTicker ticker_;  // last: started once the rest is ready, stopped first
};

}  // namespace knitsim::cli
