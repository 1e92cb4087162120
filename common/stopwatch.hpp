#pragma once
/// Wall-clock timing for the reports (steady clock): seconds between two points, or since one.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

namespace wovenform::common {

using Clock = std::chrono::steady_clock;

/// Seconds from a to b [s].
inline double seconds_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

/// Seconds elapsed since t0 [s].
inline double seconds_since(Clock::time_point t0) { return seconds_between(t0, Clock::now()); }

/// A duration as a reader wants it in a summary line: three significant digits below 100 s
/// ("10.9 s", "0.142 s"), whole seconds above ("848 s"), with the minutes from 10 min on
/// ("3251 s (54 min)").
inline std::string format_duration(double s) {
  char buf[64];
  if (!std::isfinite(s) || s < 0) return "? s";
  if (s < 100)
    std::snprintf(buf, sizeof buf, "%.3g s", s);
  else if (s < 600)
    std::snprintf(buf, sizeof buf, "%.0f s", s);
  else
    std::snprintf(buf, sizeof buf, "%.0f s (%.0f min)", s, s / 60);
  return buf;
}

}  // namespace wovenform::common
