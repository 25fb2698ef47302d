// Stopwatch: milliseconds since a steady-clock time point, for the timings reports carry.
#pragma once

#include <chrono>

namespace dextwin::sim {

inline double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace dextwin::sim
