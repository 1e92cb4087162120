#pragma once
/// Wall-clock timing for the reports (steady clock): seconds between two points, or since one.
#include <chrono>

namespace wovenform::common {

using Clock = std::chrono::steady_clock;

/// Seconds from a to b [s].
inline double seconds_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

/// Seconds elapsed since t0 [s].
inline double seconds_since(Clock::time_point t0) { return seconds_between(t0, Clock::now()); }

}  // namespace wovenform::common
