#pragma once
/// \file
/// Tracking-error metrics of the paper's third experiment (docs/paper-notes.md "Tracking error"):
/// per control step the angle of the target off the FOV centre (the body forward axis);
/// cumulative = the sum over steps, maximum = the largest; also the sum of T(ψ) of EAROL
/// Eq. (T) without the dead zone, and how often the mount actually sees the target.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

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

/// One control step of a tracking run, as the experiment logs it.
struct TrackingStep {
  double t_s = 0.0;
  double angle_deg = 0.0;      ///< |angle| of the true target off the FOV centre [deg]
  bool line_of_sight = false;  ///< target in line of sight within the detector's modelled range
  bool true_track = false;     ///< the reported track was the target at this step
};

/// Time of the first step whose reported track is the target (NaN: never).
inline double first_true_track_s(const std::vector<TrackingStep>& steps) {
  for (const TrackingStep& s : steps) {
    if (s.true_track) return s.t_s;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

/// Two runs over the same steps: a step of either run keeps its line-of-sight flag only where
/// the other run has a step at the same time (within tolerance_s) that has it too; steps
/// without a partner lose it. Both runs flying the same route at the same times log the same
/// control steps; their flags can still differ by a few steps, because the sensor sits off the
/// body's axis and moves with the yaw.
inline void share_line_of_sight(std::vector<TrackingStep>& a, std::vector<TrackingStep>& b,
                                double tolerance_s = 1e-3) {
  std::size_t j = 0;
  std::vector<bool> b_matched(b.size(), false);
  for (TrackingStep& s : a) {
    while (j < b.size() && b[j].t_s < s.t_s - tolerance_s) ++j;
    const bool partner = j < b.size() && std::abs(b[j].t_s - s.t_s) <= tolerance_s;
    const bool both = partner && s.line_of_sight && b[j].line_of_sight;
    s.line_of_sight = both;
    if (partner) {
      b[j].line_of_sight = both;
      b_matched[j] = true;
    }
  }
  for (std::size_t k = 0; k < b.size(); ++k) {
    if (!b_matched[k]) b[k].line_of_sight = false;
  }
}

/// The paper's tracking figures over a window (docs/paper-notes.md "Tracking error"): from t_from_s
/// on, over the steps with the target in line of sight and within the modelled range.
struct WindowedTracking {
  double cumulative_deg = 0.0;     ///< Σ angle
  double max_deg = 0.0;            ///< max angle
  double t_sum = 0.0;              ///< Σ T(ψ) = (angle/π)² outside the dead zone (EAROL Eq. (T))
  double mean_deg = 0.0;           ///< Σ angle / counted steps
  long counted_steps = 0;
  double line_of_sight_pct = 0.0;  ///< counted steps / steps from t_from_s on [%]
};

/// Counts `steps` over the window [t_from_s, end) (a NaN t_from_s counts nothing).
inline WindowedTracking windowed_tracking(const std::vector<TrackingStep>& steps, double t_from_s,
                                          double dead_zone_deg) {
  WindowedTracking w;
  long after = 0;
  for (const TrackingStep& s : steps) {
    if (!(s.t_s >= t_from_s)) continue;
    ++after;
    if (!s.line_of_sight) continue;
    ++w.counted_steps;
    w.cumulative_deg += s.angle_deg;
    w.max_deg = std::max(w.max_deg, s.angle_deg);
    if (s.angle_deg > dead_zone_deg) w.t_sum += (s.angle_deg / 180.0) * (s.angle_deg / 180.0);
  }
  if (w.counted_steps > 0) w.mean_deg = w.cumulative_deg / static_cast<double>(w.counted_steps);
  if (after > 0) w.line_of_sight_pct = 100.0 * static_cast<double>(w.counted_steps) / static_cast<double>(after);
  return w;
}

}  // namespace earol::yaw
