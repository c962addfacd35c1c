// How the tables over (n.v, roughness) are built (dfg.cpp, sheen.cpp): row by row over a few
// threads, since each process integrates them at its first use.
#pragma once

#include <algorithm>
#include <thread>
#include <vector>

namespace shadelab::shading {

// Calls row(j) for each j in [0, size), the rows split over up to 8 threads.
template <class Row>
void forEachRowInParallel(int size, const Row& row) {
  const int threads = int(std::clamp(std::thread::hardware_concurrency(), 1u, 8u));
  const auto rows = [&](int first) {
    for (int j = first; j < size; j += threads) row(j);
  };
  std::vector<std::thread> workers;
  for (int t = 1; t < threads; ++t) workers.emplace_back(rows, t);
  rows(0);
  for (std::thread& w : workers) w.join();
}

}  // namespace shadelab::shading
