#pragma once
/// \file
/// Angle helpers of the yaw planner. Every yaw difference in earol::yaw goes through
/// `angle_diff`, so paths across ±π cost what they turn, not 2π minus it.

#include <cmath>

#include "earol/core/math.hpp"

namespace earol::yaw {

/// Wrap an angle into [−π, π) [rad].
inline double wrap_angle(double a_rad) {
  double w = std::fmod(a_rad + kPi, 2.0 * kPi);
  if (w < 0.0) w += 2.0 * kPi;
  return w - kPi;
}

/// The signed smallest rotation from b to a, in [−π, π) [rad].
inline double angle_diff(double a_rad, double b_rad) { return wrap_angle(a_rad - b_rad); }

/// The representative of `a_rad` closest to `reference_rad` (for unwrapping a sequence).
inline double unwrap_near(double a_rad, double reference_rad) {
  return reference_rad + angle_diff(a_rad, reference_rad);
}

/// Heading of a horizontal direction, atan2 (never atan of the ratio: docs/paper-notes.md) [rad].
inline double heading_of(double dx, double dy) { return std::atan2(dy, dx); }

}  // namespace earol::yaw
