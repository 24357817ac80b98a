#pragma once
// A thread that redraws a progress line on the terminal: `tick` is called every `period` while
// the object lives, only when stderr is a terminal (pipes and files get no progress lines), and
// the destructor stops it before returning, so `tick` may use the owner's members.

#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

namespace knitsim::cli {

class TerminalTicker {
 public:
  TerminalTicker(std::chrono::milliseconds period, std::function<void()> tick) {
    if (isatty(STDERR_FILENO) != 1) return;
    thread_ = std::thread([this, period, tick = std::move(tick)] {
      std::unique_lock lock(mutex_);
      while (!wake_.wait_for(lock, period, [this] { return done_; })) {
        lock.unlock();
        tick();
        lock.lock();
      }
    });
  }
  TerminalTicker(const TerminalTicker&) = delete;
  TerminalTicker& operator=(const TerminalTicker&) = delete;
  ~TerminalTicker() { stop(); }

  //! Whether a ticker thread was started (stderr is a terminal).
  [[nodiscard]] bool running() const { return thread_.joinable(); }

  //! Stops the thread; no tick runs after it returns.
  void stop() {
    if (!thread_.joinable()) return;
    {
      const std::lock_guard lock(mutex_);
      done_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }

 private:
  std::mutex mutex_;
  std::condition_variable wake_;
  bool done_ = false;
  std::thread thread_;
};

}  // namespace knitsim::cli
