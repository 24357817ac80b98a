#pragma once
// What the benchmarks share: the peak resident memory of one benchmark, reported as a counter.

#include <benchmark/benchmark.h>

#include <cstddef>
#include <fstream>
#include <streambuf>
#include <string>

namespace knitsim::bench {

//! Resets the process's peak resident set (VmHWM) to what is resident now (Linux >= 4.0: "5" in
//! /proc/self/clear_refs), so that the next peakResidentMiB() is this benchmark's own peak.
inline void resetPeakResident() { std::ofstream("/proc/self/clear_refs") << "5"; }

//! VmHWM from /proc/self/status, in MiB; 0 where it cannot be read.
inline double peakResidentMiB() {
  std::ifstream status("/proc/self/status");
  std::string key;
  while (status >> key) {
    if (key == "VmHWM:") {
      double kib = 0.0;
      status >> kib;
      return kib / 1024.0;
    }
    status.ignore(1 << 12, '\n');
  }
  return 0.0;
}

//! The peak since resetPeakResident(), as the counter "peak_rss_MiB".
inline void reportPeakResident(benchmark::State& state) {
  state.counters["peak_rss_MiB"] = peakResidentMiB();
}

//! A stream that counts what it is given and keeps nothing: an exporter's share of the time
//! without the kernel's, and files larger than the machine's memory.
class DiscardingBuffer : public std::streambuf {
 public:
  [[nodiscard]] std::size_t count() const { return count_; }

 protected:
  std::streamsize xsputn(const char*, std::streamsize n) override {
    count_ += static_cast<std::size_t>(n);
    return n;
  }
  int_type overflow(int_type c) override {
    ++count_;
    return traits_type::not_eof(c);
  }

 private:
  std::size_t count_ = 0;
};

}  // namespace knitsim::bench
