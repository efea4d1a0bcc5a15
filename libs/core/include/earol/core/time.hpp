#pragma once
/// \file
/// Timestamps. earol keeps time as double seconds (`stamp_s`): at Unix epochs this resolves
/// about 0.2 µs, finer than any sensor clock it reads. Sensor files carry integer
/// nanoseconds; convert at the edge with these helpers.

#include <cmath>
#include <cstdint>

namespace earol {

using Seconds = double;

constexpr double kNanosecondsPerSecond = 1e9;

inline Seconds seconds_from_ns(std::int64_t stamp_ns) {
  // Split to keep full precision of large stamps.
  const std::int64_t whole = stamp_ns / 1000000000LL;
  const std::int64_t rest = stamp_ns % 1000000000LL;
  return static_cast<double>(whole) + static_cast<double>(rest) * 1e-9;
}

inline std::int64_t ns_from_seconds(Seconds stamp_s) {
  return static_cast<std::int64_t>(std::llround(stamp_s * kNanosecondsPerSecond));
}

}  // namespace earol
