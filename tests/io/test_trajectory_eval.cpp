// `earol eval` metrics against hand-computed values on small synthetic trajectory pairs.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <vector>
#include <random>

#include "earol/core/error.hpp"
#include "earol/io/trajectory_eval.hpp"

namespace {

using earol::io::EvalConfig;
using earol::io::TumPose;
constexpr double kPi = 3.14159265358979323846;

TumPose pose(double t, const Eigen::Vector3d& p, double yaw = 0.0) {
  TumPose out;
  out.stamp_s = t;
  out.T.setIdentity();
  out.T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  out.T.translation() = p;
  return out;
}

Eigen::Isometry3d offset_transform() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(30.0 * kPi / 180.0, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(2.0 * kPi / 180.0, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(1.0, 2.0, 3.0);
  return T;
}

TEST(TrajectoryEval, RigidOffsetHasZeroAteAndRpeButTiltShowsAsZDrift) {
  // Reference: 10 m along y with a weave in x, flat. Estimate: the same path seen through a
  // rigid offset with 2° of roll. Umeyama removes the offset entirely (ATE 0, RPE 0), but the
  // first-pose position+yaw alignment keeps the roll: after 10 m along y the estimate has
  // climbed Δy·sin 2° = 10·sin 2° = 0.348995 m (Rz does not change z; Rx(φ) maps y to
  // z = y sin φ).
  std::vector<TumPose> ref, est;
  const Eigen::Isometry3d T = offset_transform();
  for (int i = 0; i <= 100; ++i) {
    const TumPose r =
        pose(0.1 * i, Eigen::Vector3d(2.0 * std::sin(0.05 * i), 0.1 * i, 0.0), 0.01 * i);
    TumPose e = r;
    e.T = T * r.T;
    ref.push_back(r);
    est.push_back(e);
  }
  const auto r = earol::io::evaluate_trajectory(est, ref);
  EXPECT_EQ(r.matched_poses, 101u);
  EXPECT_LT(r.ate_rmse_m, 1e-9);
  EXPECT_LT(r.ate_max_m, 1e-9);
  EXPECT_NEAR(r.z_drift_max_m, 10.0 * std::sin(2.0 * kPi / 180.0), 1e-9);
  EXPECT_GT(r.rpe_segments, 0u);
  EXPECT_LT(r.rpe_trans_pct, 1e-9);
  EXPECT_LT(r.rpe_rot_deg_per_m, 1e-9);
  // The alignment found is the inverse of the offset.
  EXPECT_LT((r.T_ref_est.matrix() - T.inverse().matrix()).norm(), 1e-9);
}

TEST(TrajectoryEval, AlternatingVerticalNoiseGivesItsAmplitudeAsAte) {
  // 40 poses on a circle of radius 5 m with ±0.1 m of z noise alternating in sign. The noise
  // has zero mean and is uncorrelated with the positions (Σ(−1)^k e^{ikθ} = 0), so the best
  // rigid alignment is the identity: ATE rmse = max = 0.1 m. z drift after the first-pose
  // alignment is |d_k − d_0| = 0.2 m at every odd k.
  std::vector<TumPose> ref, est;
  const int n = 40;
  for (int k = 0; k < n; ++k) {
    const double th = 2.0 * kPi * k / n;
    const Eigen::Vector3d p(5.0 * std::cos(th), 5.0 * std::sin(th), 1.0);
    ref.push_back(pose(0.1 * k, p));
    est.push_back(pose(0.1 * k, p + Eigen::Vector3d(0, 0, (k % 2 == 0 ? 0.1 : -0.1))));
  }
  const auto r = earol::io::evaluate_trajectory(est, ref);
  EXPECT_NEAR(r.ate_rmse_m, 0.1, 1e-12);
  EXPECT_NEAR(r.ate_max_m, 0.1, 1e-12);
  EXPECT_NEAR(r.ate_mean_m, 0.1, 1e-12);
  EXPECT_NEAR(r.z_drift_max_m, 0.2, 1e-12);
  EXPECT_LT((r.T_ref_est.matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-12);
}

TEST(TrajectoryEval, ScaleErrorGivesRpeInPercentAndAteByHand) {
  // 20 m straight line sampled every 0.5 m; the estimate is 1 % too long. Every 10 m segment
  // is then 0.1 m too long: RPE = 1 %, no rotation error. Rigid alignment can only shift the
  // line: residuals 0.01·(x_k − x̄), so ATE rmse = 0.01·std(x) = 0.01·0.5·√((41²−1)/12) and
  // max = 0.01·10 m.
  std::vector<TumPose> ref, est;
  for (int k = 0; k <= 40; ++k) {
    ref.push_back(pose(0.1 * k, Eigen::Vector3d(0.5 * k, 0, 0)));
    est.push_back(pose(0.1 * k, Eigen::Vector3d(1.01 * 0.5 * k, 0, 0)));
  }
  const auto r = earol::io::evaluate_trajectory(est, ref);
  EXPECT_EQ(r.rpe_segments, 21u);  // starts at 0 … 10 m
  EXPECT_NEAR(r.rpe_trans_pct, 1.0, 1e-9);
  EXPECT_NEAR(r.rpe_rot_deg_per_m, 0.0, 1e-12);
  EXPECT_NEAR(r.ate_rmse_m, 0.01 * 0.5 * std::sqrt((41.0 * 41.0 - 1.0) / 12.0), 1e-9);
  EXPECT_NEAR(r.ate_max_m, 0.1, 1e-9);
  EXPECT_NEAR(r.ref_length_m, 20.0, 1e-12);
  // A 5 m segment gives the same percentage over more segments.
  EvalConfig cfg;
  cfg.segment_m = 5.0;
  const auto r5 = earol::io::evaluate_trajectory(est, ref, cfg);
  EXPECT_EQ(r5.rpe_segments, 31u);
  EXPECT_NEAR(r5.rpe_trans_pct, 1.0, 1e-9);
}

TEST(TrajectoryEval, YawDriftGivesRpeRotationByHand) {
  // Exact positions along x, heading drifting 1 mrad per 0.5 m step: each 10 m segment (20
  // steps) accumulates 0.02 rad, i.e. 0.02·180/π / 10 deg/m. The translation error of the
  // segment starting at step i is |R_z(−ψ_i)Δp − Δp| = 2·sin(ψ_i/2)·10 m.
  std::vector<TumPose> ref, est;
  for (int k = 0; k <= 40; ++k) {
    ref.push_back(pose(0.1 * k, Eigen::Vector3d(0.5 * k, 0, 0)));
    est.push_back(pose(0.1 * k, Eigen::Vector3d(0.5 * k, 0, 0), 0.001 * k));
  }
  const auto r = earol::io::evaluate_trajectory(est, ref);
  ASSERT_EQ(r.rpe_segments, 21u);
  EXPECT_NEAR(r.rpe_rot_deg_per_m, 0.02 * 180.0 / kPi / 10.0, 1e-9);
  double pct = 0.0;
  for (int i = 0; i <= 20; ++i) pct += 100.0 * 2.0 * std::sin(0.0005 * i) * 10.0 / 10.0;
  EXPECT_NEAR(r.rpe_trans_pct, pct / 21.0, 1e-9);
  EXPECT_NEAR(r.z_drift_max_m, 0.0, 1e-12);
}

TEST(TrajectoryEval, UmeyamaIsALocalMinimumOfTheAlignmentCost) {
  // Independent check of the closed form: no small rigid perturbation lowers the cost.
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Eigen::Vector3d> est, ref;
  const Eigen::Isometry3d T = offset_transform();
  for (int i = 0; i < 60; ++i) {
    const Eigen::Vector3d p(3.0 * g(rng), 2.0 * g(rng), 0.5 * g(rng));
    est.push_back(p);
    ref.push_back(T * p + 0.05 * Eigen::Vector3d(g(rng), g(rng), g(rng)));
  }
  const Eigen::Isometry3d A = earol::io::umeyama_se3(est, ref);
  auto cost = [&](const Eigen::Isometry3d& X) {
    double c = 0.0;
    for (std::size_t i = 0; i < est.size(); ++i) c += (ref[i] - X * est[i]).squaredNorm();
    return c;
  };
  const double c0 = cost(A);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d w = 1e-3 * Eigen::Vector3d(g(rng), g(rng), g(rng));
    const Eigen::Vector3d v = 1e-3 * Eigen::Vector3d(g(rng), g(rng), g(rng));
    Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
    D.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
    D.translation() = v;
    EXPECT_GE(cost(D * A), c0 - 1e-12);
  }
  EXPECT_NEAR(A.linear().determinant(), 1.0, 1e-12);
  EXPECT_LT((A.matrix() - T.matrix()).norm(), 0.05);
}

TEST(TrajectoryEval, AssociatesByNearestStampWithinTolerance) {
  std::vector<TumPose> ref, est;
  for (int k = 0; k < 10; ++k) ref.push_back(pose(1.0 * k, Eigen::Vector3d(k, 0, 0)));
  // 0.004 s off: matched; 0.3 s off: not; two estimates near one reference: matched once.
  est = {pose(0.004, {0, 0, 0}), pose(1.3, {1, 0, 0}), pose(2.0, {2, 0, 0}), pose(2.003, {2, 0, 0}),
         pose(4.996, {5, 0, 0})};
  const auto pairs = earol::io::associate_poses(est, ref, 0.01);
  ASSERT_EQ(pairs.size(), 3u);
  EXPECT_EQ(pairs[0], std::make_pair(std::size_t{0}, std::size_t{0}));
  EXPECT_EQ(pairs[1], std::make_pair(std::size_t{2}, std::size_t{2}));
  EXPECT_EQ(pairs[2], std::make_pair(std::size_t{4}, std::size_t{5}));
  EvalConfig wide;
  wide.max_dt_s = 0.5;
  EXPECT_EQ(earol::io::associate_poses(est, ref, wide.max_dt_s).size(), 4u);
}

TEST(TrajectoryEval, BadInputIsAnError) {
  std::vector<TumPose> ref, est;
  for (int k = 0; k < 5; ++k) ref.push_back(pose(k, Eigen::Vector3d(k, 0, 0)));
  est = {pose(0.0, {0, 0, 0}), pose(10.0, {1, 0, 0})};  // only one match
  try {
    earol::io::evaluate_trajectory(est, ref);
    ADD_FAILURE() << "expected an error";
  } catch (const earol::Error& e) {
    EXPECT_NE(std::string(e.what()).find("only 1 pose"), std::string::npos) << e.what();
  }
  EXPECT_THROW(earol::io::evaluate_trajectory({}, ref), earol::Error);
  std::vector<TumPose> unsorted = ref;
  std::swap(unsorted[1], unsorted[2]);
  EXPECT_THROW(earol::io::evaluate_trajectory(unsorted, ref), earol::Error);
  std::vector<TumPose> nan = ref;
  nan[2].T.translation().y() = std::nan("");
  EXPECT_THROW(earol::io::evaluate_trajectory(nan, ref), earol::Error);
  EvalConfig bad;
  bad.segment_m = 0.0;
  EXPECT_THROW(earol::io::evaluate_trajectory(ref, ref, bad), earol::Error);
}

// --- Levelled z drift (issue 20) ---------------------------------------------------------

using earol::io::StampedGravity;

/// Horizontal-axis rotation by `angle` about the unit axis (cos a, sin a, 0).
Eigen::Matrix3d tilt(double angle, double axis_heading) {
  return Eigen::AngleAxisd(angle, Eigen::Vector3d(std::cos(axis_heading), std::sin(axis_heading), 0))
      .toRotationMatrix();
}

/// A flight as a recording makes it: 2 s at rest at (1, −2, 0.1), then 60 s along a weaving
/// path that climbs to 1.5 m, yaw turning; 10 Hz poses from t = 100 s.
std::vector<TumPose> resting_flight() {
  std::vector<TumPose> ref;
  for (int i = 0; i <= 620; ++i) {
    const double t = 0.1 * i;
    const double s = std::max(0.0, t - 2.0);
    const Eigen::Vector3d p(1.0 + s, -2.0 + 3.0 * std::sin(0.1 * s), 0.1 + 1.5 * std::min(1.0, s / 5.0));
    ref.push_back(pose(100.0 + t, p, 0.3 + 0.02 * s));
  }
  return ref;
}

/// Height error injected into the estimate at time t since the start: none at rest, then a
/// slow bump with its largest magnitude, 0.0375 m, at t = 32 s.
double injected_dz(double t) {
  const double s = std::max(0.0, t - 2.0);
  return 0.0375 * std::sin(kPi * s / 60.0);
}

TEST(TrajectoryEval, LevelledZDriftOfATiltedOffsetCopyIsTheInjectedHeightError) {
  // The estimate is the ground truth with a known height error, seen from a frame tilted by
  // 2.5° (about a horizontal axis at 35°), turned by 50° in yaw and shifted: the frame
  // FAST-LIO2 outputs (its first IMU frame). Its gravity estimate is the true gravity in that
  // frame. Levelled by it and aligned after the 2 s rest, what remains is the injected error.
  const std::vector<TumPose> ref = resting_flight();
  const Eigen::Matrix3d R_off =
      Eigen::AngleAxisd(50.0 * kPi / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
      tilt(2.5 * kPi / 180.0, 35.0 * kPi / 180.0);
  const Eigen::Vector3d t_off(4.0, 5.0, -6.0);
  std::vector<TumPose> est;
  std::vector<StampedGravity> gravity;
  double expected = 0.0;
  for (const TumPose& r : ref) {
    const double t = r.stamp_s - 100.0;
    TumPose e = r;
    e.T.translation().z() += injected_dz(t);
    e.T.linear() = R_off * r.T.linear();
    e.T.translation() = R_off * e.T.translation() + t_off;
    est.push_back(e);
    gravity.push_back({r.stamp_s, R_off * Eigen::Vector3d(0, 0, -9.79)});
    if (t >= 2.0 - 1e-9) expected = std::max(expected, std::abs(injected_dz(t)));
  }
  const auto r = earol::io::evaluate_trajectory(est, ref, {}, gravity);
  EXPECT_NEAR(r.levelled_alignment_stamp_s, 102.0, 1e-9);
  EXPECT_NEAR(expected, 0.0375, 1e-4);
  EXPECT_NEAR(r.z_drift_max_m_levelled, expected, 1e-9);
  EXPECT_NEAR(r.z_drift_max_m_levelled_final, expected, 1e-9);  // one tilt throughout
  // Not levelled, the 2.5° tilt over the 60 m path is metres of height.
  EXPECT_GT(r.z_drift_max_m, 1.0);
  // Without its gravity the same estimate reads as tilted: the metric sees it.
  EXPECT_GT(earol::io::evaluate_trajectory(est, ref).z_drift_max_m_levelled, 1.0);
}

TEST(TrajectoryEval, LevelledZDriftFollowsATimeVaryingGravityEstimate) {
  // An output frame whose tilt wanders with time (0 → 1.5° → 0.5°, axis turning), levelled
  // about the resting position, as earol levels its map frame by its current gravity estimate:
  // p_est = R(t)(p_true − p_rest) + p_rest. Each pose levelled by its own gravity gives the
  // injected height error back; levelling every pose by the first gravity does not.
  const std::vector<TumPose> ref = resting_flight();
  const Eigen::Vector3d p_rest = ref.front().T.translation();
  std::vector<TumPose> est;
  std::vector<StampedGravity> gravity;
  double expected = 0.0;
  for (const TumPose& r : ref) {
    const double t = r.stamp_s - 100.0;
    const Eigen::Matrix3d R =
        tilt((1.5 * std::sin(kPi * t / 40.0) + 0.5 * t / 62.0) * kPi / 180.0, 0.02 * t);
    TumPose e = r;
    e.T.translation().z() += injected_dz(t);
    e.T.linear() = R * r.T.linear();
    e.T.translation() = R * (e.T.translation() - p_rest) + p_rest;
    est.push_back(e);
    gravity.push_back({r.stamp_s + 0.002, R * Eigen::Vector3d(0, 0, -9.81)});
    if (t >= 2.0 - 1e-9) expected = std::max(expected, std::abs(injected_dz(t)));
  }
  const auto r = earol::io::evaluate_trajectory(est, ref, {}, gravity);
  EXPECT_NEAR(r.z_drift_max_m_levelled, expected, 1e-9);
  EXPECT_GT(r.z_drift_max_m, 0.3);
  std::vector<StampedGravity> fixed = gravity;
  for (StampedGravity& g : fixed) g.gravity = gravity.front().gravity;
  EXPECT_GT(earol::io::evaluate_trajectory(est, ref, {}, fixed).z_drift_max_m_levelled, 0.3);
}

TEST(TrajectoryEval, LevelledByTheLastGravityMeasuresTheMapFrame) {
  // The case the two levelled figures tell apart: a map frame tilted by a fixed 0.15° (the
  // turn-on accelerometer bias read as tilt at rest) in which the poses are exact but for the
  // injected height error, and a gravity estimate that starts at the rest's wrong vertical and
  // finds the true one at t = 30 s (a yaw turn). Levelled by the last gravity, only the injected
  // error is left; levelled pose by pose, the 0.15° before the turn counts over the first leg.
  const std::vector<TumPose> ref = resting_flight();
  const Eigen::Vector3d p_rest = ref.front().T.translation();
  const Eigen::Matrix3d R_map = tilt(0.15 * kPi / 180.0, -1.2);
  std::vector<TumPose> est;
  std::vector<StampedGravity> gravity;
  // Brute force: each pose's height error with the levelling it gets (yaw alignment leaves z).
  double expected = 0.0, expected_per_pose = 0.0;
  for (const TumPose& r : ref) {
    const double t = r.stamp_s - 100.0;
    TumPose e = r;
    e.T.translation().z() += injected_dz(t);
    e.T.linear() = R_map * r.T.linear();
    e.T.translation() = R_map * (e.T.translation() - p_rest) + p_rest;
    est.push_back(e);
    const Eigen::Matrix3d R_believed = t < 30.0 ? Eigen::Matrix3d::Identity() : R_map;
    gravity.push_back({r.stamp_s, R_believed * Eigen::Vector3d(0, 0, -9.81)});
    if (t >= 2.0 - 1e-9) {
      expected = std::max(expected, std::abs(injected_dz(t)));
      const double z_levelled = (R_believed.transpose() * (e.T.translation() - p_rest)).z();
      expected_per_pose =
          std::max(expected_per_pose, std::abs(z_levelled - (r.T.translation() - p_rest).z()));
    }
  }
  const auto r = earol::io::evaluate_trajectory(est, ref, {}, gravity);
  EXPECT_NEAR(r.z_drift_max_m_levelled_final, expected, 1e-9);
  EXPECT_NEAR(r.z_drift_max_m_levelled, expected_per_pose, 1e-9);
  EXPECT_GT(r.z_drift_max_m_levelled, expected + 0.02);
}

TEST(TrajectoryEval, LevelledZDriftAlignsAfterTheRest) {
  // A height offset that exists only during the rest (the estimate settles) is not drift:
  // with rest_s = 2 it is aligned away, with rest_s = 0 it counts in full.
  std::vector<TumPose> ref = resting_flight(), est = ref;
  for (TumPose& e : est) {
    if (e.stamp_s < 101.95) e.T.translation().z() -= 0.05;
  }
  EXPECT_NEAR(earol::io::evaluate_trajectory(est, ref).z_drift_max_m_levelled, 0.0, 1e-12);
  EvalConfig no_rest;
  no_rest.rest_s = 0.0;
  const auto r = earol::io::evaluate_trajectory(est, ref, no_rest);
  EXPECT_NEAR(r.levelled_alignment_stamp_s, 100.0, 1e-12);
  EXPECT_NEAR(r.z_drift_max_m_levelled, 0.05, 1e-12);
  // Counted from a later stream start, the alignment moves with it.
  EvalConfig later;
  later.reference_start_s = 109.95;
  EXPECT_NEAR(earol::io::evaluate_trajectory(est, ref, later).levelled_alignment_stamp_s, 112.0, 1e-9);
}

TEST(TrajectoryEval, LevellingRotationTakesGravityToMinusZWithoutYaw) {
  for (const Eigen::Vector3d& g : {Eigen::Vector3d(0.3, -0.2, -9.7), Eigen::Vector3d(0, 0, -1),
                                  Eigen::Vector3d(2.0, 1.0, -0.5)}) {
    const Eigen::Matrix3d R = earol::io::levelling_rotation(g);
    EXPECT_LT((R * g.normalized() - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
    // Its axis is horizontal: the axis (the eigenvector of eigenvalue 1) has no z.
    const Eigen::AngleAxisd aa(R);
    if (aa.angle() > 1e-9) {
      EXPECT_NEAR(aa.axis().z(), 0.0, 1e-12);
    }
  }
  EXPECT_THROW(earol::io::levelling_rotation(Eigen::Vector3d(0, 0, 9.8)), earol::Error);
  EXPECT_THROW(earol::io::levelling_rotation(Eigen::Vector3d::Zero()), earol::Error);
  EXPECT_THROW(earol::io::levelling_rotation(Eigen::Vector3d(std::nan(""), 0, -9.8)), earol::Error);
}

TEST(TrajectoryEval, GravityFilesRoundTripAndBadOnesAreErrors) {
  const std::vector<StampedGravity> g = {{1000.1, {0.01, -0.02, -9.81}}, {1000.2, {0.0, 0.1 / 3.0, -9.8}}};
  const auto back = earol::io::parse_gravity(earol::io::format_gravity(g), "text");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[1].stamp_s, g[1].stamp_s);
  EXPECT_EQ(back[1].gravity, g[1].gravity);
  EXPECT_EQ(earol::io::parse_gravity("# c\n\n1 0 0 -9.8\n", "x").size(), 1u);
  for (const char* bad : {"1 0 0\n", "1 0 0 -9.8 5\n", "1 0 0 0\n", "2 0 0 -9.8\n1 0 0 -9.8\n",
                          "1 nan 0 -9.8\n", "a b c d\n"}) {
    EXPECT_THROW(earol::io::parse_gravity(bad, "bad.txt"), earol::Error) << bad;
  }
  try {
    earol::io::parse_gravity("1 0 0 -9.8\n1 0 0 -9.8\n", "g.txt");
    ADD_FAILURE() << "expected an error";
  } catch (const earol::Error& e) {
    EXPECT_NE(std::string(e.what()).find("g.txt:2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(earol::io::read_gravity("/nonexistent/gravity.txt"), earol::Error);
  // A pose without a gravity stamp near it is an error, not a silent fallback.
  const std::vector<TumPose> ref = resting_flight();
  const std::vector<StampedGravity> early = {{100.0, {0, 0, -9.8}}};
  EXPECT_THROW(earol::io::evaluate_trajectory(ref, ref, {}, early), earol::Error);
}

}  // namespace

namespace {

using earol::io::ReferenceSelector;

// Stamps of the reference poses an association pairs with, in estimate order.
std::vector<double> paired_ref_stamps(const std::vector<TumPose>& est,
                                      const std::vector<TumPose>& ref, double max_dt) {
  std::vector<double> out;
  for (const auto& [i, j] : earol::io::associate_poses(est, ref, max_dt)) {
    out.push_back(est[i].stamp_s);
    out.push_back(ref[j].stamp_s);
  }
  return out;
}

// One streamed case: reference at ~100 Hz with jitter and a gap, estimates at ~10 Hz, some
// before the first reference, some on exact ties (binary fractions), some after the last.
// `lead` = how many reference poses arrive ahead of the estimate they bracket (negative:
// estimates arrive first).
void check_selector_matches_full_association(std::uint32_t seed, int lead) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.003, 0.003);
  std::vector<TumPose> ref, est;
  for (int k = 0; k < 3000; ++k) {
    if (k > 1200 && k < 1260) continue;  // a 0.6 s gap in the reference
    // Exact binary stamps up to k = 1500 (ties below are exact), jittered after.
    const double t = 1.0 + k / 128.0 + (k <= 1500 || k % 7 == 0 ? 0.0 : jitter(rng) * 0.5);
    ref.push_back(pose(t, Eigen::Vector3d(0.1 * t, std::sin(t), 0.01 * t * t), 0.05 * t));
  }
  for (double t = 0.9; t < ref.back().stamp_s + 0.2; t += 0.1) {
    // Every fifth stamp exactly midway between two reference stamps (a tie: the earlier wins).
    const double ts = (static_cast<int>(std::lround(t * 10)) % 5 == 0)
                          ? 1.0 + (2.0 * std::floor((t - 1.0) * 128.0) + 1.0) / 256.0
                          : t + jitter(rng);
    if (est.empty() || ts >= est.back().stamp_s)
      est.push_back(pose(ts, Eigen::Vector3d(0.1 * ts, std::sin(ts) + 0.01, 0.01 * ts * ts), 0.05 * ts));
    if (est.size() % 13 == 0) est.push_back(est.back());  // a repeated stamp
  }
  const double max_dt = 0.01;
  ReferenceSelector sel(max_dt);
  std::size_t r = 0, e = 0, max_window = 0;
  while (r < ref.size() || e < est.size()) {
    // Feed references until `lead` of them are past the next estimate stamp, then the stamp.
    const bool ref_due =
        r < ref.size() &&
        (e >= est.size() ||
         (lead >= 0 ? ref[r].stamp_s <= est[e].stamp_s ||
                          (r >= static_cast<std::size_t>(lead) &&
                           ref[r - static_cast<std::size_t>(lead)].stamp_s <= est[e].stamp_s)
                    : ref[r].stamp_s + 0.01 * -lead < est[e].stamp_s));
    if (ref_due) {
      sel.add_reference(ref[r++]);
    } else {
      sel.add_estimate_stamp(est[e++].stamp_s);
    }
    max_window = std::max(max_window, sel.memory_bytes());
  }
  const std::vector<TumPose>& kept = sel.finish();
  EXPECT_LE(kept.size(), est.size());
  EXPECT_LT(kept.size() * 5, ref.size());
  const auto full = paired_ref_stamps(est, ref, max_dt);
  ASSERT_GT(full.size(), 400u);
  EXPECT_EQ(paired_ref_stamps(est, kept, max_dt), full) << "seed " << seed << " lead " << lead;
  // evaluate_trajectory needs increasing estimate stamps: without the repeats.
  std::vector<TumPose> est_unique;
  for (const auto& p : est)
    if (est_unique.empty() || p.stamp_s > est_unique.back().stamp_s) est_unique.push_back(p);
  const auto a = earol::io::evaluate_trajectory(est_unique, ref);
  const auto b = earol::io::evaluate_trajectory(est_unique, kept);
  EXPECT_EQ(a.matched_poses, b.matched_poses);
  EXPECT_EQ(a.ate_rmse_m, b.ate_rmse_m);
  EXPECT_EQ(a.z_drift_max_m, b.z_drift_max_m);
  EXPECT_EQ(a.rpe_trans_pct, b.rpe_trans_pct);
  EXPECT_EQ(a.rpe_rot_deg_per_m, b.rpe_rot_deg_per_m);
  // The levelled z drift counts the rest from the reference's start: the selector's first
  // kept pose is later, so the stream's first stamp is passed in.
  EvalConfig from_start;
  from_start.reference_start_s = ref.front().stamp_s;
  const auto c = earol::io::evaluate_trajectory(est_unique, kept, from_start);
  EXPECT_EQ(a.z_drift_max_m_levelled, c.z_drift_max_m_levelled);
  EXPECT_EQ(a.levelled_alignment_stamp_s, c.levelled_alignment_stamp_s);
}

TEST(ReferenceSelector, KeepsExactlyWhatTheFullAssociationPairs) {
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    for (int lead : {0, 1, 5, 40, -3}) check_selector_matches_full_association(seed, lead);
  }
}

TEST(ReferenceSelector, AllReferencesFirstOrAllEstimatesFirst) {
  std::vector<TumPose> ref, est;
  for (int k = 0; k < 500; ++k) ref.push_back(pose(k * 0.01, Eigen::Vector3d(k * 0.01, 0, 0)));
  for (int k = 0; k < 50; ++k) est.push_back(pose(k * 0.1 + 0.004, Eigen::Vector3d(k * 0.1, 0, 0)));
  const auto full = paired_ref_stamps(est, ref, 0.01);
  ReferenceSelector refs_first, ests_first;
  for (const auto& p : ref) refs_first.add_reference(p);
  for (const auto& p : est) refs_first.add_estimate_stamp(p.stamp_s);
  for (const auto& p : est) ests_first.add_estimate_stamp(p.stamp_s);
  for (const auto& p : ref) ests_first.add_reference(p);
  EXPECT_EQ(paired_ref_stamps(est, refs_first.finish(), 0.01), full);
  EXPECT_EQ(paired_ref_stamps(est, ests_first.finish(), 0.01), full);
  EXPECT_EQ(ests_first.kept().size(), 50u);
}

TEST(ReferenceSelector, RejectsUnorderedStamps) {
  ReferenceSelector sel;
  sel.add_reference(pose(1.0, Eigen::Vector3d::Zero()));
  EXPECT_THROW(sel.add_reference(pose(1.0, Eigen::Vector3d::Zero())), earol::Error);
  EXPECT_THROW(sel.add_reference(pose(0.5, Eigen::Vector3d::Zero())), earol::Error);
  sel.add_estimate_stamp(2.0);
  EXPECT_THROW(sel.add_estimate_stamp(1.9), earol::Error);
  EXPECT_THROW(sel.add_estimate_stamp(std::nan("")), earol::Error);
  EXPECT_THROW(ReferenceSelector(0.0), earol::Error);
}

// NEES against its definition: errors drawn from the very covariance the estimate reports
// give mean ε ≈ 3 and ≈ 1 % above the χ²₃ 99 % bound; a covariance four times too small
// (over-confidence) gives ε four times larger.
struct NeesCase {
  std::vector<earol::io::TumPose> est, ref;
  std::vector<earol::io::StampedPoseCovariance> cov;
};

NeesCase nees_case(double reported_scale, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  // A full 6 × 6 covariance with correlated blocks (only the 3 × 3 diagonal blocks enter).
  Eigen::Matrix<double, 6, 6> A;
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) A(r, c) = 0.3 * g(rng);
  A.diagonal().array() += 1.0;
  Eigen::Matrix<double, 6, 6> Sigma = 1e-4 * A * A.transpose();
  const Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt(Sigma);
  const Eigen::Matrix<double, 6, 6> L = llt.matrixL();
  NeesCase c;
  for (int k = 0; k < 3000; ++k) {
    const double t = 0.1 * k;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = (Eigen::AngleAxisd(0.01 * k, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(0.2 * std::sin(0.03 * k), Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    T.translation() = Eigen::Vector3d(0.5 * t, std::sin(0.1 * t), 1.0 + 0.1 * t);
    c.ref.push_back({t, T});
    Eigen::Isometry3d E = T;
    if (t > 2.05) {  // the alignment pose (first after the 2 s rest) is exact
      Eigen::Matrix<double, 6, 1> z;
      for (int i = 0; i < 6; ++i) z(i) = g(rng);
      const Eigen::Matrix<double, 6, 1> e = L * z;
      E.translation() += e.head<3>();  // estimate = truth + δp
      // truth = estimate · Exp(δθ)  ⇒  estimate = truth · Exp(−δθ)
      E.linear() = T.linear() * Eigen::AngleAxisd(e.tail<3>().norm(), e.tail<3>().normalized())
                                    .toRotationMatrix()
                                    .transpose();
    }
    c.est.push_back({t, E});
    c.cov.push_back({t, reported_scale * Sigma});
  }
  return c;
}

TEST(Nees, ConsistentCovarianceGivesThreeAndOnePercent) {
  const NeesCase c = nees_case(1.0, 5);
  const earol::io::NeesResult n = earol::io::evaluate_nees(c.est, c.cov, c.ref);
  EXPECT_GT(n.poses, 2900u);
  // Mean of χ²₃ over ~2,980 samples: std √(6/N) ≈ 0.045.
  EXPECT_NEAR(n.position_mean, 3.0, 0.2);
  EXPECT_NEAR(n.rotation_mean, 3.0, 0.2);
  EXPECT_NEAR(n.position_median, 2.366, 0.2);
  EXPECT_NEAR(n.position_over_chi2_99_pct, 1.0, 0.6);
  EXPECT_NEAR(n.rotation_over_chi2_99_pct, 1.0, 0.6);
}

TEST(Nees, OverconfidentCovarianceIsFlagged) {
  const NeesCase c = nees_case(0.25, 5);
  const earol::io::NeesResult n = earol::io::evaluate_nees(c.est, c.cov, c.ref);
  EXPECT_NEAR(n.position_mean, 12.0, 0.8);
  EXPECT_NEAR(n.rotation_mean, 12.0, 0.8);
  EXPECT_GT(n.position_over_chi2_99_pct, 30.0);
}

TEST(Nees, YawOffsetOfTheEstimateFrameIsAlignedAway) {
  // The same case with the estimate in a frame turned 1 rad about z and shifted: the
  // alignment at the first pose after the rest removes it, the figures stay.
  NeesCase c = nees_case(1.0, 6);
  const NeesCase same = c;
  Eigen::Isometry3d W = Eigen::Isometry3d::Identity();
  W.linear() = Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  W.translation() = Eigen::Vector3d(3.0, -2.0, 0.0);
  for (auto& p : c.est) p.T = W * p.T;
  for (auto& q : c.cov) {  // position block rotated into the new frame
    q.covariance.topLeftCorner<3, 3>() =
        W.linear() * q.covariance.topLeftCorner<3, 3>() * W.linear().transpose();
    q.covariance.topRightCorner<3, 3>() = W.linear() * q.covariance.topRightCorner<3, 3>();
    q.covariance.bottomLeftCorner<3, 3>() = q.covariance.topRightCorner<3, 3>().transpose();
  }
  const earol::io::NeesResult a = earol::io::evaluate_nees(c.est, c.cov, c.ref);
  const earol::io::NeesResult b = earol::io::evaluate_nees(same.est, same.cov, same.ref);
  EXPECT_NEAR(a.position_mean, b.position_mean, 1e-6);
  EXPECT_NEAR(a.rotation_mean, b.rotation_mean, 1e-6);
}

TEST(Nees, RejectsBadCovariancesAndMissingStamps) {
  NeesCase c = nees_case(1.0, 7);
  std::vector<earol::io::StampedPoseCovariance> bad = c.cov;
  bad[100].covariance.setZero();
  EXPECT_THROW(earol::io::evaluate_nees(c.est, bad, c.ref), earol::Error);
  std::vector<earol::io::StampedPoseCovariance> few(c.cov.begin(), c.cov.begin() + 50);
  EXPECT_THROW(earol::io::evaluate_nees(c.est, few, c.ref), earol::Error);
  EXPECT_THROW(earol::io::evaluate_nees(c.est, {}, c.ref), earol::Error);
}

}  // namespace
