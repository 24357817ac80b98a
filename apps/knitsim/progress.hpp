#pragma once
// A progress line on the terminal: "\rexporting  45%" on stderr, only when stderr is a terminal
// and the job has already taken more than a second (short jobs and pipes stay quiet), and cleared
// when the job ends. A ticker thread draws it, five times a second, so the line appears after a
// second even while the library is inside one long step (a render's draw) and reports nothing.

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <string>
#include <thread>

#include "knitsim/progress.hpp"

namespace knitsim::cli {

class TerminalProgress {
 public:
  //! `label` is the verb shown, e.g. "exporting".
  explicit TerminalProgress(std::string label) : label_(std::move(label)) {
    if (isatty(STDERR_FILENO) == 1) ticker_ = std::thread([this] { tick(); });
  }
  TerminalProgress(const TerminalProgress&) = delete;
  TerminalProgress& operator=(const TerminalProgress&) = delete;
  ~TerminalProgress() { clear(); }

  //! The callback to hand to the library; it refers to this object. Cheap: it stores a number.
  [[nodiscard]] ProgressCallback callback() {
    return [this](double fraction) { fraction_.store(std::clamp(fraction, 0.0, 1.0)); };
  }

  //! Stops the ticker and erases the line, if one was drawn.
  void clear() {
    if (!ticker_.joinable()) return;
    {
      const std::lock_guard lock(mutex_);
      done_ = true;
    }
    wake_.notify_all();
    ticker_.join();
    if (drawn_) {
      std::fprintf(stderr, "\r%*s\r", static_cast<int>(label_.size()) + 5, "");
      std::fflush(stderr);
    }
  }

 private:
  void tick() {
    const auto start = std::chrono::steady_clock::now();
    int shown = -1;
    std::unique_lock lock(mutex_);
    while (!wake_.wait_for(lock, std::chrono::milliseconds(200), [this] { return done_; })) {
      if (std::chrono::steady_clock::now() - start < std::chrono::seconds(1)) continue;
      const int percent = static_cast<int>(fraction_.load() * 100.0);
      if (percent == shown) continue;
      shown = percent;
      drawn_ = true;
      std::fprintf(stderr, "\r%s %3d%%", label_.c_str(), percent);
      std::fflush(stderr);
    }
  }

  std::string label_;
  std::atomic<double> fraction_{0.0};
  std::mutex mutex_;
  std::condition_variable wake_;
  bool done_ = false;
  bool drawn_ = false;  // written by the ticker, read after joining it
  std::thread ticker_;
};

}  // namespace knitsim::cli
