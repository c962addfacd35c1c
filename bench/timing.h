// Timing for the benchmark programs: medians, the wall clock around a call, and the process's
// CPU time (all threads), which on a machine shared with other work says what a frame costs
// when wall time is inflated by the others.
#pragma once

#include <algorithm>
#include <chrono>
#include <ctime>
#include <vector>

namespace shadelab::bench {

inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

inline double processCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

template <typename F>
double wallMs(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace shadelab::bench
