// The tracking experiment's window (docs/paper-notes.md "Tracking error") on a hand-built run.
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

TEST(WindowedTracking, SharedLineOfSightIsTheIntersectionByTime) {
  // b logs one step less (t = 2 missing) and loses sight at t = 3 where a still has it.
  std::vector<TrackingStep> a = {step(0, 1, true, false), step(1, 2, true, true), step(2, 3, true, true),
                                 step(3, 4, true, true), step(4, 5, false, true)};
  std::vector<TrackingStep> b = {step(0, 10, true, false), step(1.0004, 20, true, true), step(3, 40, false, true),
                                 step(4, 50, true, true), step(5, 60, true, true)};
  share_line_of_sight(a, b);
  const std::vector<bool> a_expected = {true, true, false, false, false};
  const std::vector<bool> b_expected = {true, true, false, false, false};  // t = 5 has no partner
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].line_of_sight, a_expected[i]) << "a step " << i;
  for (std::size_t i = 0; i < b.size(); ++i) EXPECT_EQ(b[i].line_of_sight, b_expected[i]) << "b step " << i;
  EXPECT_EQ(windowed_tracking(a, 0.0, 10.0).counted_steps, windowed_tracking(b, 0.0, 10.0).counted_steps);
}

}  // namespace
}  // namespace earol::yaw
