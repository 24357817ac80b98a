#pragma once
// What the benchmarks share: the peak resident memory of one benchmark, reported as a counter.

#include <benchmark/benchmark.h>

#include <fstream>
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

}  // namespace knitsim::bench
