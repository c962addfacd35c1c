// Counted work. Algorithms whose cost must stay linear (or bounded) in their input add the
// units of work they do (loop iterations, comparisons, tree nodes visited) to a per-thread
// counter, so that tests hold them to it by counting rather than timing: input 8x as large
// must count about 8x the work.
#pragma once

#include <cstdint>

namespace shadelab::work {

inline thread_local std::uint64_t t_count = 0;

inline void add(std::uint64_t units) { t_count += units; }
inline std::uint64_t count() { return t_count; }
inline void reset() { t_count = 0; }

}  // namespace shadelab::work
