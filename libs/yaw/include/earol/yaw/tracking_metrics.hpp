#pragma once
/// \file
/// Tracking-error metrics of the paper's third experiment (PAPER-NOTES "Tracking error"):
/// per control step the angle of the target off the FOV centre (the body forward axis);
/// cumulative = the sum over steps, maximum = the largest; also the sum of T(ψ) of EAROL
/// Eq. (T) without the dead zone, and how often the mount actually sees the target.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "earol/yaw/visibility.hpp"

namespace earol::yaw {

struct TrackingMetrics {
  long steps = 0;
  long visible_steps = 0;       ///< steps the tilted MID360 sees the target (MountVisibility)
  double cumulative_rad = 0.0;  ///< Σ |offset| [rad]
  double max_rad = 0.0;         ///< max |offset| [rad]
  double cumulative_t = 0.0;    ///< Σ (offset/π)² (EAROL Eq. (T), no dead zone)

  /// Add one control step: target at p_rel_world from the body, vehicle yaw yaw_rad.
  void add(const Eigen::Vector3d& p_rel_world, double yaw_rad, const MountVisibility* visibility) {
    const double off = std::abs(MountVisibility::fov_offset_rad(p_rel_world, yaw_rad));
    ++steps;
    cumulative_rad += off;
    max_rad = std::max(max_rad, off);
    cumulative_t += (off / kPi) * (off / kPi);
    if (visibility != nullptr && visibility->is_visible(p_rel_world, yaw_rad)) ++visible_steps;
  }

  double mean_rad() const { return steps > 0 ? cumulative_rad / static_cast<double>(steps) : 0.0; }
  double visible_fraction() const {
    return steps > 0 ? static_cast<double>(visible_steps) / static_cast<double>(steps) : 0.0;
  }
};

}  // namespace earol::yaw
