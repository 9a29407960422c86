#pragma once
// Clocks the run records read: wall time since a point (run.json's seconds, progress lines) and
// the calling thread's CPU time (benchmarks on a shared machine, where wall time would count
// other jobs).
#include <chrono>
#include <ctime>

namespace ppi::timing {

/// Wall-clock seconds from `t0` to now.
inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// CPU seconds the calling thread has used.
inline double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

}  // namespace ppi::timing
