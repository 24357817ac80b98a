#pragma once
// A progress line on the terminal: "\rexporting  45%" on stderr, only when stderr is a terminal
// and the job has already taken more than a second (short jobs and pipes stay quiet), redrawn
// when the percentage changes, and cleared when the job ends.

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>

#include "knitsim/progress.hpp"

namespace knitsim::cli {

class TerminalProgress {
 public:
  //! `label` is the verb shown, e.g. "exporting".
  explicit TerminalProgress(std::string label)
      : label_(std::move(label)), enabled_(isatty(STDERR_FILENO) == 1) {}
  TerminalProgress(const TerminalProgress&) = delete;
  TerminalProgress& operator=(const TerminalProgress&) = delete;
  ~TerminalProgress() { clear(); }

  //! The callback to hand to the library; it refers to this object.
  [[nodiscard]] ProgressCallback callback() {
    return [this](double fraction) { update(fraction); };
  }

  void update(double fraction) {
    if (!enabled_) return;
    if (std::chrono::steady_clock::now() - start_ < std::chrono::seconds(1)) return;
    const int percent = static_cast<int>(std::clamp(fraction, 0.0, 1.0) * 100.0);
    if (percent == shown_) return;
    shown_ = percent;
    std::fprintf(stderr, "\r%s %3d%%", label_.c_str(), percent);
    std::fflush(stderr);
  }

  //! Erases the line, if one was drawn; the next message starts at the left margin.
  void clear() {
    if (shown_ < 0) return;
    std::fprintf(stderr, "\r%*s\r", static_cast<int>(label_.size()) + 5, "");
    std::fflush(stderr);
    shown_ = -1;
  }

 private:
  std::string label_;
  bool enabled_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  int shown_ = -1;
};

}  // namespace knitsim::cli
