// The tracking experiment's window (PAPER-NOTES "Tracking error") on a hand-built run.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "earol/yaw/tracking_metrics.hpp"

namespace earol::yaw {
namespace {

TrackingStep step(double t, double angle_deg, bool sight, bool track) {
  TrackingStep s;
  s.t_s = t;
  s.angle_deg = angle_deg;
  s.line_of_sight = sight;
  s.true_track = track;
  return s;
}

TEST(WindowedTracking, CountsFromAcquisitionOverLineOfSightOnly) {
  // 10 steps: acquired at t = 3; the ring is out of sight at t = 5 and 6.
  const std::vector<TrackingStep> run = {
      step(0, 170, true, false), step(1, 160, false, false), step(2, 150, true, false),
      step(3, 40, true, true),   step(4, 20, true, true),    step(5, 179, false, true),
      step(6, 178, false, false), step(7, 5, true, true),    step(8, 90, true, true),
      step(9, 30, true, true)};
  EXPECT_DOUBLE_EQ(first_true_track_s(run), 3.0);
  const WindowedTracking w = windowed_tracking(run, first_true_track_s(run), 10.0);
  EXPECT_EQ(w.counted_steps, 5);  // t = 3, 4, 7, 8, 9
  EXPECT_DOUBLE_EQ(w.cumulative_deg, 40 + 20 + 5 + 90 + 30);
  EXPECT_DOUBLE_EQ(w.max_deg, 90.0);
  EXPECT_DOUBLE_EQ(w.mean_deg, 185.0 / 5.0);
  // Σ (angle/180)² outside the 10° dead zone: the 5° step costs nothing.
  const double t_sum = std::pow(40 / 180.0, 2) + std::pow(20 / 180.0, 2) + std::pow(90 / 180.0, 2) +
                       std::pow(30 / 180.0, 2);
  EXPECT_NEAR(w.t_sum, t_sum, 1e-12);
  EXPECT_DOUBLE_EQ(w.line_of_sight_pct, 100.0 * 5.0 / 7.0);
}

TEST(WindowedTracking, SharedWindowAndNeverAcquired) {
  // The other run's earlier acquisition opens the window for this one too (same steps).
  const std::vector<TrackingStep> late = {step(0, 100, true, false), step(1, 120, true, false),
                                          step(2, 10, true, true)};
  const WindowedTracking w = windowed_tracking(late, 1.0, 10.0);
  EXPECT_EQ(w.counted_steps, 2);
  EXPECT_DOUBLE_EQ(w.max_deg, 120.0);
  const std::vector<TrackingStep> never = {step(0, 100, true, false), step(1, 120, true, false)};
  EXPECT_TRUE(std::isnan(first_true_track_s(never)));
  const WindowedTracking none = windowed_tracking(never, first_true_track_s(never), 10.0);
  EXPECT_EQ(none.counted_steps, 0);
  EXPECT_DOUBLE_EQ(none.cumulative_deg, 0.0);
  EXPECT_DOUBLE_EQ(none.line_of_sight_pct, 0.0);
}

}  // namespace
}  // namespace earol::yaw
