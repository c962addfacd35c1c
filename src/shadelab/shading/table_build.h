// How the tables over (n.v, roughness) are integrated (dfg.cpp, energy.cpp, sheen.cpp): by
// the build, once, not by every process at its first use. make_tables_tool.cpp calls the
// compute*Table functions and writes their numbers into the library (tables.cpp).
#pragma once

#include <algorithm>
#include <cstddef>
#include <thread>
#include <vector>

namespace shadelab::shading {

// The NoV = 0 column: the integrals have a finite limit there, but l = reflect(-v, h) with v
// on the horizon is degenerate, so the column is evaluated just above it.
inline constexpr float kTableMinNoV = 1e-4f;

// A size x size table of `channels` floats per entry, row-major with NoV = i / (size - 1)
// (at least kTableMinNoV) varying fastest and roughness = j / (size - 1): entry(NoV,
// roughness, out) writes an entry's channels to out. The rows are split over up to 8 threads.
template <class Entry>
std::vector<float> computeTable(int size, int channels, const Entry& entry) {
  std::vector<float> table(std::size_t(channels * size * size));
  const int threads = int(std::clamp(std::thread::hardware_concurrency(), 1u, 8u));
  const auto rows = [&](int first) {
    for (int j = first; j < size; j += threads)
      for (int i = 0; i < size; ++i)
        entry(std::max(float(i) / float(size - 1), kTableMinNoV), float(j) / float(size - 1),
              table.data() + std::size_t(channels * (j * size + i)));
  };
  std::vector<std::thread> workers;
  for (int t = 1; t < threads; ++t) workers.emplace_back(rows, t);
  rows(0);
  for (std::thread& w : workers) w.join();
  return table;
}

}  // namespace shadelab::shading
