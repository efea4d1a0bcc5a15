// The YawPlanner facade: the paper's limiting cases (β = 1 tracks, α = 1 explores, γ = 1
// holds), the dead zone, the yaw-rate limit, fallbacks, bad input and the baselines.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "earol/core/platform.hpp"
#include "earol/yaw/angles.hpp"
#include "earol/yaw/visibility.hpp"
#include "earol/yaw/yaw_planner.hpp"

namespace {

using earol::deg_to_rad;
using earol::kPi;
using earol::Trajectory;
using earol::yaw::angle_diff;
using earol::yaw::Config;
using earol::yaw::YawPlan;
using earol::yaw::YawPlanner;
using earol::yaw::YawRequest;

/// p(t) = p0 + v t over `duration_s`.
Trajectory constant_velocity(const Eigen::Vector3d& p0, const Eigen::Vector3d& v,
                             double duration_s) {
  Trajectory::Coefficients c(3, 2);
  c.col(0) = p0;
  c.col(1) = v;
  Trajectory traj;
  traj.add_piece(duration_s, c);
  return traj;
}

earol::TargetEstimate target_at(const Eigen::Vector3d& p, const Eigen::Vector3d& v, double stamp) {
  earol::TargetEstimate t;
  t.p_world = p;
  t.v_world = v;
  t.stamp_s = stamp;
  t.tracked = true;
  t.confidence = 1.0;  // β is scaled by the confidence: a confirmed track tracks at full β
  return t;
}

/// Cells on a ring of radius 0.5 … 2.5 m around `centre`; those whose bearing lies in
/// [lo, hi] are unknown (1 bit), the others known (0 bit).
earol::yaw::CellSectorEntropy half_unknown_map(const Eigen::Vector3d& centre, double lo,
                                               double hi) {
  std::vector<earol::yaw::CellSectorEntropy::Cell> cells;
  for (double r = 0.5; r <= 2.5; r += 0.25) {
    for (double a = -kPi; a < kPi; a += deg_to_rad(5.0)) {
      const bool unknown = angle_diff(a, 0.5 * (lo + hi)) >= -0.5 * (hi - lo) &&
                           angle_diff(a, 0.5 * (lo + hi)) <= 0.5 * (hi - lo);
      cells.push_back(
          {centre + Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0.0), unknown ? 1.0 : 0.0});
    }
  }
  earol::yaw::CellSectorEntropy src(cells, deg_to_rad(30.0), 2.6);
  return src;
}

Config weights(double a, double b, double g) {
  Config c;
  c.alpha = a;
  c.beta = b;
  c.gamma = g;
  return c;
}

void expect_rate_limited(const YawPlan& plan, const Config& cfg) {
  for (std::size_t k = 1; k < plan.layer_yaws_rad.size(); ++k) {
    EXPECT_LE(std::abs(angle_diff(plan.layer_yaws_rad[k], plan.layer_yaws_rad[k - 1])),
              cfg.max_step_rad() + 1e-9);
  }
  EXPECT_LE(plan.spline.max_abs_rate(), cfg.max_yaw_rate_rads * (1 + 1e-9));
  for (double t = plan.spline.start_time_s(); t <= plan.spline.end_time_s(); t += 0.002)
    EXPECT_LE(std::abs(plan.sample(t).yaw_rate_rads), cfg.max_yaw_rate_rads * (1 + 1e-9));
}

TEST(YawPlanner, YawRateLimitIsNeverExceeded) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 60; ++trial) {
    Config cfg;
    cfg.search = trial % 2 ? earol::yaw::SearchAlgorithm::kDijkstra
                           : earol::yaw::SearchAlgorithm::kLayeredDp;
    cfg.mode = static_cast<earol::yaw::YawMode>(trial % 3);
    cfg.max_yaw_rate_rads = 0.8 + 1.5 * std::abs(u(rng));
    YawPlanner planner(cfg);
    const Trajectory traj = constant_velocity(Eigen::Vector3d(u(rng), u(rng), 1.0),
                                              Eigen::Vector3d(u(rng), u(rng), 0.0) * 2.0, 5.0);
    const earol::TargetEstimate target = target_at(Eigen::Vector3d(u(rng) * 5, u(rng) * 5, 0.5),
                                                   Eigen::Vector3d(u(rng), u(rng), 0), 0.0);
    const auto map = half_unknown_map(Eigen::Vector3d::Zero(), u(rng) * kPi, u(rng) * kPi + kPi);
    YawRequest req;
    req.trajectory = &traj;
    req.t_now_s = 0.0;
    req.yaw_rad = u(rng) * kPi;
    req.yaw_rate_rads = u(rng) * cfg.max_yaw_rate_rads;  // either sign, up to the limit
    req.target = &target;
    req.entropy = &map;
    const YawPlan plan = planner.plan(req);
    ASSERT_EQ(plan.status, YawPlan::Status::kOk) << plan.message;
    expect_rate_limited(plan, cfg);
  }
}

TEST(YawPlanner, DeadZoneGivesNoMotion) {
  Config cfg = weights(0.0, 0.9, 0.1);
  cfg.dead_zone_deg = 15.0;
  YawPlanner planner(cfg);
  const Trajectory traj = constant_velocity(Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 0, 0), 5.0);
  for (double yaw0 : {0.03, 2.0, -3.1}) {
    // A target 10° off the yaw, moving with the drone: inside ψ_th for the whole horizon.
    const Eigen::Vector3d rel(5.0 * std::cos(yaw0 + deg_to_rad(10)),
                              5.0 * std::sin(yaw0 + deg_to_rad(10)), 0.0);
    const earol::TargetEstimate target = target_at(rel, Eigen::Vector3d(1, 0, 0), 0.0);
    YawRequest req;
    req.trajectory = &traj;
    req.yaw_rad = yaw0;
    req.target = &target;
    const YawPlan plan = planner.plan(req);
    ASSERT_EQ(plan.status, YawPlan::Status::kOk);
    for (double y : plan.layer_yaws_rad) EXPECT_NEAR(angle_diff(y, yaw0), 0.0, 1e-9);
    EXPECT_NEAR(plan.cost, 0.0, 1e-12);
    EXPECT_LT(plan.spline.max_abs_rate(), 1e-9);
    // The same target 25° off (outside ψ_th) makes it turn towards it.
    const Eigen::Vector3d rel2(5.0 * std::cos(yaw0 + deg_to_rad(25)),
                               5.0 * std::sin(yaw0 + deg_to_rad(25)), 0.0);
    const earol::TargetEstimate target2 = target_at(rel2, Eigen::Vector3d(1, 0, 0), 0.0);
    req.target = &target2;
    const YawPlan turn = planner.plan(req);
    EXPECT_GT(angle_diff(turn.layer_yaws_rad.back(), yaw0), deg_to_rad(8.0));
  }
}

TEST(YawPlanner, BetaOneKeepsAMovingTargetCentred) {
  // Receding horizon at 10 Hz: the drone flies along +x at 1 m/s, the target circles it at
  // 4 m with 0.5 rad/s (well within the yaw-rate limit). With β = 1 the target stays within
  // the dead zone plus one node spacing, after the initial turn.
  Config cfg = weights(0.0, 1.0, 0.0);
  YawPlanner planner(cfg);
  const Trajectory traj =
      constant_velocity(Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 0, 0), 30.0);
  double yaw = 0.0, rate = 0.0;
  double worst_after_acquisition = 0.0;
  const double w_target = 0.5;
  for (int step = 0; step < 150; ++step) {
    const double t = 0.1 * step;
    const Eigen::Vector3d p_drone = traj.position(t);
    const double a = 1.2 + w_target * t;
    const Eigen::Vector3d rel(4.0 * std::cos(a), 4.0 * std::sin(a), -0.5);
    const Eigen::Vector3d v_rel(-4.0 * w_target * std::sin(a), 4.0 * w_target * std::cos(a), 0.0);
    const earol::TargetEstimate target =
        target_at(p_drone + rel, v_rel + Eigen::Vector3d(1, 0, 0), t);
    YawRequest req;
    req.trajectory = &traj;
    req.t_now_s = t;
    req.yaw_rad = yaw;
    req.yaw_rate_rads = rate;
    req.target = &target;
    const YawPlan plan = planner.plan(req);
    ASSERT_EQ(plan.status, YawPlan::Status::kOk);
    const auto next = plan.sample(t + 0.1);
    yaw = next.yaw_rad;
    rate = next.yaw_rate_rads;
    if (t > 2.5) {  // 1.2 rad to catch up at ≥ 0.87 − 0.5 rad/s
      const Eigen::Vector3d rel_next = target.predict_position(t + 0.1) - traj.position(t + 0.1);
      const double off = std::abs(angle_diff(std::atan2(rel_next.y(), rel_next.x()), yaw));
      worst_after_acquisition = std::max(worst_after_acquisition, off);
    }
  }
  EXPECT_LT(worst_after_acquisition, deg_to_rad(cfg.dead_zone_deg + cfg.yaw_resolution_deg + 2.0));
}

TEST(YawPlanner, AlphaOneTurnsToTheHighEntropySide) {
  Config cfg = weights(1.0, 0.0, 0.0);
  cfg.layers = 20;  // 20 × 10° reaches every side within the horizon
  YawPlanner planner(cfg);
  const Trajectory traj = Trajectory::hold(Eigen::Vector3d(0, 0, 1), 5.0);
  for (double side : {0.5 * kPi, -0.5 * kPi, 3.0}) {
    // Unknown cells within ±40° of `side`, everything else known.
    const auto map =
        half_unknown_map(Eigen::Vector3d(0, 0, 1), side - deg_to_rad(40), side + deg_to_rad(40));
    YawRequest req;
    req.trajectory = &traj;
    req.yaw_rad = 0.0;
    req.entropy = &map;
    const YawPlan plan = planner.plan(req);
    ASSERT_EQ(plan.status, YawPlan::Status::kOk);
    // The best sector is centred on `side`; the plan heads there as fast as allowed and ends
    // within the unknown region.
    EXPECT_LT(std::abs(angle_diff(plan.layer_yaws_rad.back(), side)), deg_to_rad(15.0)) << side;
    EXPECT_GT(std::abs(angle_diff(plan.layer_yaws_rad[1], 0.0)), 0.0) << side;
  }
}

TEST(YawPlanner, GammaOneHoldsTheYaw) {
  // γ → 1 with a target and unknown space that pull the yaw away. The node costs are at most
  // α + β per layer, so with α = β = ε turning saves at most 2ε·L = 2e-3 over the horizon,
  // while the smallest turn (one 5° grid step) costs γ·(5°)² = 7.6e-3: the optimum holds the
  // yaw, and only the energy term γE makes it so (with α = β = 0 every path would cost 0 and
  // a planner without γE could hold by its tie-break).
  const double eps = 3.5e-4;
  Config cfg = weights(eps, eps, 1.0 - 2.0 * eps);
  cfg.search = earol::yaw::SearchAlgorithm::kLayeredDp;  // same optimum, faster here
  ASSERT_LT(2.0 * eps * cfg.layers, cfg.gamma * std::pow(deg_to_rad(cfg.yaw_resolution_deg), 2));
  YawPlanner planner(cfg);
  Config free_cfg = weights(0.5, 0.5, 0.0);
  free_cfg.search = earol::yaw::SearchAlgorithm::kLayeredDp;
  YawPlanner free_planner(free_cfg);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int pulled = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Trajectory traj =
        constant_velocity(Eigen::Vector3d::Zero(), Eigen::Vector3d(u(rng), u(rng), 0), 5.0);
    const auto map = half_unknown_map(Eigen::Vector3d::Zero(), 1.0, 2.0);
    const earol::TargetEstimate target =
        target_at(Eigen::Vector3d(-3, 2, 0), Eigen::Vector3d::Zero(), 0.0);
    YawRequest req;
    req.trajectory = &traj;
    req.yaw_rad = u(rng) * kPi;
    req.target = &target;
    req.entropy = &map;
    const YawPlan plan = planner.plan(req);
    ASSERT_EQ(plan.status, YawPlan::Status::kOk);
    ASSERT_EQ(plan.layer_yaws_rad.size(), static_cast<std::size_t>(cfg.layers) + 1);
    for (double y : plan.layer_yaws_rad) EXPECT_NEAR(angle_diff(y, req.yaw_rad), 0.0, 1e-9);
    EXPECT_LE(plan.cost, 2.0 * eps * cfg.layers);
    // The same scene without γE turns away from the current yaw.
    const YawPlan free_plan = free_planner.plan(req);
    ASSERT_EQ(free_plan.status, YawPlan::Status::kOk);
    double turned = 0.0;
    for (double y : free_plan.layer_yaws_rad)
      turned = std::max(turned, std::abs(angle_diff(y, req.yaw_rad)));
    if (turned > deg_to_rad(10.0)) ++pulled;
  }
  EXPECT_GE(pulled, 15);
}

TEST(YawPlanner, DijkstraAndDpGiveTheSameOptimum) {
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    Config a;
    a.prune = trial % 2 == 0;
    a.search = earol::yaw::SearchAlgorithm::kLayeredDp;
    Config b = a;
    b.search = earol::yaw::SearchAlgorithm::kDijkstra;
    YawPlanner pa(a), pb(b);
    const Trajectory traj =
        constant_velocity(Eigen::Vector3d::Zero(), Eigen::Vector3d(u(rng), u(rng), 0), 5.0);
    const auto map = half_unknown_map(Eigen::Vector3d::Zero(), u(rng) * 3, u(rng) * 3 + 3);
    const earol::TargetEstimate target =
        target_at(Eigen::Vector3d(u(rng) * 4, u(rng) * 4, 0), Eigen::Vector3d::Zero(), 0.0);
    YawRequest req;
    req.trajectory = &traj;
    req.yaw_rad = u(rng) * kPi;
    req.target = &target;
    req.entropy = &map;
    const YawPlan ra = pa.plan(req), rb = pb.plan(req);
    EXPECT_NEAR(ra.cost, rb.cost, 1e-12);
    if (a.prune) {
      EXPECT_LT(rb.nodes_expanded, 10 * 72);
    }
  }
}

/// Entropy that is NaN (unavailable) within ±`half_width` of a direction.
class HoleySource final : public earol::yaw::SectorEntropySource {
 public:
  HoleySource(double centre, double half_width) : centre_(centre), half_width_(half_width) {}
  double sector_entropy(const Eigen::Vector3d&, double yaw) const override {
    return std::abs(angle_diff(yaw, centre_)) <= half_width_ ? std::nan("") : 0.5;
  }
  double max_sector_entropy() const override { return 1.0; }

 private:
  double centre_, half_width_;
};

TEST(YawPlanner, FallsBackWhenPruningLeavesNoPath) {
  YawPlanner planner;
  const Trajectory traj = Trajectory::hold(Eigen::Vector3d::Zero(), 5.0);
  YawRequest req;
  req.trajectory = &traj;
  req.yaw_rad = 0.2;
  const HoleySource holes(0.2, deg_to_rad(90.0));  // everything reachable is infeasible
  req.entropy = &holes;
  const YawPlan unpruned = planner.plan(req);
  EXPECT_EQ(unpruned.status, YawPlan::Status::kFallbackUnpruned) << unpruned.message;
  EXPECT_FALSE(unpruned.message.empty());
  EXPECT_TRUE(unpruned.usable());
  // It heads out of the unavailable band at the rate limit and ends outside it.
  EXPECT_GT(std::abs(angle_diff(unpruned.layer_yaws_rad.back(), 0.2)), deg_to_rad(90.0));
  expect_rate_limited(unpruned, planner.config());

  const HoleySource everywhere(0.0, kPi);
  req.entropy = &everywhere;
  const YawPlan held = planner.plan(req);
  EXPECT_EQ(held.status, YawPlan::Status::kFallbackHold);
  ASSERT_TRUE(held.usable());
  EXPECT_NEAR(held.sample(1.0).yaw_rad, 0.2, 1e-9);
}

TEST(YawPlanner, BadInputGivesAStatusWithAMessage) {
  const Trajectory traj = Trajectory::hold(Eigen::Vector3d::Zero(), 5.0);
  YawRequest req;
  req.trajectory = &traj;
  req.yaw_rad = 1.0;
  {
    YawPlanner planner(weights(0.3, 0.3, 0.3));
    const YawPlan plan = planner.plan(req);
    EXPECT_EQ(plan.status, YawPlan::Status::kInvalidInput);
    EXPECT_NE(plan.message.find("alpha + beta + gamma"), std::string::npos) << plan.message;
    ASSERT_TRUE(plan.usable());  // never nothing: the current yaw is held
    EXPECT_NEAR(plan.sample(0.5).yaw_rad, 1.0, 1e-12);
    EXPECT_THROW(weights(0.3, 0.3, 0.3).validate(), earol::Error);
  }
  YawPlanner planner;
  EXPECT_NE(planner.set_weights(0.5, 0.6, 0.1), "");
  EXPECT_EQ(planner.config().alpha, 0.3);  // rejected: unchanged
  EXPECT_EQ(planner.set_weights(0.5, 0.4, 0.1), "");
  EXPECT_EQ(planner.config().alpha, 0.5);
  {
    earol::TargetEstimate target =
        target_at(Eigen::Vector3d(std::nan(""), 0, 0), Eigen::Vector3d::Zero(), 0.0);
    YawRequest r = req;
    r.target = &target;
    const YawPlan plan = planner.plan(r);
    EXPECT_EQ(plan.status, YawPlan::Status::kInvalidInput);
    EXPECT_NE(plan.message.find("target"), std::string::npos) << plan.message;
    EXPECT_TRUE(plan.usable());
  }
  {
    const Trajectory empty;
    YawRequest r = req;
    r.trajectory = &empty;
    const YawPlan plan = planner.plan(r);
    EXPECT_EQ(plan.status, YawPlan::Status::kInvalidInput);
    EXPECT_NE(plan.message.find("trajectory is empty"), std::string::npos) << plan.message;
    r.trajectory = nullptr;
    EXPECT_EQ(planner.plan(r).status, YawPlan::Status::kInvalidInput);
  }
  {
    YawRequest r = req;
    r.yaw_rad = std::nan("");
    const YawPlan plan = planner.plan(r);
    EXPECT_EQ(plan.status, YawPlan::Status::kInvalidInput);
    EXPECT_FALSE(plan.usable());
  }
  Config slow;
  slow.max_yaw_rate_rads = 0.05;  // (2/3)·0.05·0.2 rad is below 5°: the yaw could never move
  EXPECT_NE(slow.problem().find("resolution"), std::string::npos);
  EXPECT_THROW(earol::yaw::yaw_mode_from_string("sideways"), earol::Error);
}

TEST(YawPlanner, DifferentialBaselineFollowsTheVelocityAndHoldsWhenSlow) {
  Config cfg;
  cfg.mode = earol::yaw::YawMode::kDifferential;
  YawPlanner planner(cfg);
  const Trajectory traj =
      constant_velocity(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, -1.5, 0), 5.0);
  YawRequest req;
  req.trajectory = &traj;
  req.yaw_rad = -0.5 * kPi;
  const earol::TargetEstimate target =
      target_at(Eigen::Vector3d(0, 5, 0), Eigen::Vector3d::Zero(), 0.0);
  req.target = &target;  // ignored by the baseline
  YawPlan plan = planner.plan(req);
  for (double y : plan.layer_yaws_rad) EXPECT_NEAR(angle_diff(y, -0.5 * kPi), 0.0, 1e-12);
  req.yaw_rad = 0.0;  // starts off the velocity: turns at the rate limit towards −π/2
  plan = planner.plan(req);
  EXPECT_NEAR(angle_diff(plan.layer_yaws_rad[1], 0.0), -cfg.max_step_rad(), 1e-9);
  EXPECT_NEAR(angle_diff(plan.layer_yaws_rad.back(), -0.5 * kPi), 0.0, 1e-9);
  const Trajectory slow =
      constant_velocity(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.1, 0.1, 0), 5.0);
  req.trajectory = &slow;
  req.yaw_rad = 2.0;
  plan = planner.plan(req);
  for (double y : plan.layer_yaws_rad) EXPECT_NEAR(angle_diff(y, 2.0), 0.0, 1e-12);
}

/// The view constraint by brute force: ≥ required of the segment's samples visible.
bool way_ahead_in_view(const earol::yaw::MountVisibility& vis, const Config& cfg,
                       const Trajectory& traj, double t_layer, double yaw) {
  const Eigen::Vector3d p = traj.position(t_layer);
  const Eigen::Vector3d q = traj.position(t_layer + cfg.view_lookahead_s);
  int seen = 0;
  for (int s = 0; s < cfg.view_samples; ++s) {
    const double z = cfg.view_samples == 1
                         ? q.z()
                         : cfg.view_ground_z_m + (q.z() - cfg.view_ground_z_m) * s /
                                                     (cfg.view_samples - 1);
    seen += vis.is_visible(Eigen::Vector3d(q.x(), q.y(), z) - p, yaw);
  }
  return seen >= cfg.view_required_samples;
}

TEST(YawPlanner, TurnsToATargetBehindWhileTheWayAheadStaysInView) {
  // Flying +x at 1 m/s, 1 m above the ground; the target behind-left (bearing ≈ 143° off the
  // velocity). The look-ahead column 1 m ahead stays in the backward band (−72°…−13°) at its
  // foot, so the constraint allows facing the target: the plan ends ≤ 32° off it.
  const earol::yaw::MountVisibility vis{earol::LidarParams{}};
  const Trajectory traj =
      constant_velocity(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 0, 0), 20.0);
  const earol::TargetEstimate target =
      target_at(Eigen::Vector3d(-4, 3, 0.5), Eigen::Vector3d::Zero(), 0.0);
  YawRequest req;
  req.trajectory = &traj;
  req.yaw_rad = deg_to_rad(45.0);  // 100° more are reachable within the 2 s horizon
  req.target = &target;
  req.visibility = &vis;
  const Config cfg;  // paper weights, constraint on (1 of 5 samples, 1 s ahead)
  const YawPlan plan = YawPlanner(cfg).plan(req);
  ASSERT_EQ(plan.status, YawPlan::Status::kOk) << plan.message;
  EXPECT_EQ(plan.view_violations, 0);
  const double t_end = plan.layer_times_s.back();
  const Eigen::Vector3d d = target.p_world - traj.position(t_end);
  const double off = std::abs(angle_diff(std::atan2(d.y(), d.x()), plan.layer_yaws_rad.back()));
  EXPECT_LE(off, deg_to_rad(32.0));
  EXPECT_TRUE(vis.is_visible(d, plan.layer_yaws_rad.back()));
  for (std::size_t k = 1; k < plan.layer_yaws_rad.size(); ++k)
    EXPECT_TRUE(way_ahead_in_view(vis, cfg, traj, plan.layer_times_s[k], plan.layer_yaws_rad[k]))
        << k;

  // Requiring the whole column 5 s (5 m) ahead in view (−10°…+1° from the sensor): behind,
  // the band ends at −13°, so facing the target is now forbidden; every layer keeps the
  // column in view and the plan stops short of the target.
  Config far = cfg;
  far.view_lookahead_s = 5.0;
  far.view_required_samples = far.view_samples;
  const YawPlan held = YawPlanner(far).plan(req);
  ASSERT_EQ(held.status, YawPlan::Status::kOk) << held.message;
  EXPECT_GT(held.view_infeasible_nodes, 0);
  EXPECT_EQ(held.view_violations, 0);
  for (std::size_t k = 1; k < held.layer_yaws_rad.size(); ++k)
    EXPECT_TRUE(way_ahead_in_view(vis, far, traj, held.layer_times_s[k], held.layer_yaws_rad[k]))
        << k;
  const double off_far =
      std::abs(angle_diff(std::atan2(d.y(), d.x()), held.layer_yaws_rad.back()));
  EXPECT_GT(off_far, deg_to_rad(32.0));
  EXPECT_GT(held.layer_yaws_rad.back(), deg_to_rad(45.0));  // still turns as far as allowed

  // Starting the far case facing the target (the constraint broken at every reachable yaw):
  // no hard path, so the plan is searched softened and says so.
  req.yaw_rad = std::atan2(3.0, -4.0);
  const YawPlan soft = YawPlanner(far).plan(req);
  EXPECT_EQ(soft.status, YawPlan::Status::kFallbackViewSoft) << soft.message;
  EXPECT_TRUE(soft.usable());
  EXPECT_GT(soft.view_violations, 0);
  expect_rate_limited(soft, far);

  // Bad values are named.
  Config bad;
  bad.view_required_samples = 6;
  EXPECT_NE(bad.problem().find("view_required_samples"), std::string::npos);
  bad = Config{};
  bad.view_lookahead_s = 0.0;
  EXPECT_NE(bad.problem().find("view_lookahead_s"), std::string::npos);
  bad = Config{};
  bad.view_samples = 0;
  EXPECT_NE(bad.problem().find("view_samples"), std::string::npos);
}

TEST(YawPlanner, BetaIsScaledByTheTargetConfidence) {
  const Trajectory traj =
      constant_velocity(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.5, 0.2, 0), 10.0);
  const auto map = half_unknown_map(Eigen::Vector3d(0, 0, 1), 1.0, 2.5);
  earol::TargetEstimate target =
      target_at(Eigen::Vector3d(-2, -3, 0.5), Eigen::Vector3d(0.2, 0, 0), 0.0);
  YawRequest req;
  req.trajectory = &traj;
  req.yaw_rad = 0.4;
  req.entropy = &map;
  YawPlanner planner;
  const YawPlan no_target = planner.plan(req);
  req.target = &target;
  target.confidence = 0.0;
  const YawPlan zero = planner.plan(req);
  ASSERT_EQ(zero.status, YawPlan::Status::kOk);
  EXPECT_NEAR(zero.cost, no_target.cost, 1e-12);
  for (std::size_t k = 0; k < zero.layer_yaws_rad.size(); ++k)
    EXPECT_EQ(zero.layer_yaws_rad[k], no_target.layer_yaws_rad[k]);
  // Node costs: α(1 − H̄) + β·c·T exactly, for a few confidences.
  for (double c : {0.25, 1.0}) {
    target.confidence = c;
    planner.plan(req);
    const auto node_with = planner.last_graph().node_cost;
    target.confidence = 0.0;
    planner.plan(req);
    const auto node_without = planner.last_graph().node_cost;
    target.confidence = 1.0;
    planner.plan(req);
    const auto node_full = planner.last_graph().node_cost;
    for (std::size_t n = 0; n < node_with.size(); ++n)
      EXPECT_NEAR(node_with[n] - node_without[n], c * (node_full[n] - node_without[n]), 1e-12);
  }
  target.confidence = 1.5;
  EXPECT_EQ(planner.plan(req).status, YawPlan::Status::kInvalidInput);
  EXPECT_NE(planner.plan(req).message.find("confidence"), std::string::npos);
}

TEST(YawPlanner, TrackingCostThroughTheFovMatchesBruteForce) {
  // Node cost = α + β·T per node without an entropy source; T = 1 where the mount does not see
  // the target, else the dead-zone T of EAROL Eq. (T), from each layer's p(t) to the target
  // predicted at the layer's time.
  const earol::yaw::MountVisibility vis{earol::LidarParams{}};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Config cfg;
  cfg.view_required_samples = 0;  // tracking alone
  YawPlanner planner(cfg);
  for (int trial = 0; trial < 10; ++trial) {
    const Trajectory traj = constant_velocity(Eigen::Vector3d(u(rng), u(rng), 1.0 + 0.5 * u(rng)),
                                              Eigen::Vector3d(u(rng), u(rng), 0.2 * u(rng)), 10.0);
    earol::TargetEstimate target = target_at(
        Eigen::Vector3d(4 * u(rng), 4 * u(rng), 0.5 + 0.3 * u(rng)),
        Eigen::Vector3d(u(rng), u(rng), 0), 0.0);
    target.confidence = 0.5 + 0.5 * std::abs(u(rng));
    YawRequest req;
    req.trajectory = &traj;
    req.yaw_rad = u(rng) * kPi;
    req.target = &target;
    req.visibility = &vis;
    const YawPlan plan = planner.plan(req);
    ASSERT_EQ(plan.status, YawPlan::Status::kOk) << plan.message;
    const auto& g = planner.last_graph();
    const int N = cfg.yaw_count();
    // The grid is shifted so that the current yaw is a node.
    const double dyaw = 2.0 * kPi / N;
    const double yaw0 = plan.layer_yaws_rad[0] - g.anchor * dyaw;
    int invisible = 0;
    for (int k = 0; k < cfg.layers; ++k) {
      const double t = plan.layer_times_s[static_cast<std::size_t>(k) + 1];
      const Eigen::Vector3d p = traj.position(t);
      const Eigen::Vector3d pt = target.predict_position(t);
      for (int j = 0; j < N; ++j) {
        const double yaw = yaw0 + j * dyaw;
        double T;
        if (!vis.is_visible(pt - p, yaw)) {
          T = 1.0;
          ++invisible;
        } else {
          double off = angle_diff(std::atan2(pt.y() - p.y(), pt.x() - p.x()), yaw);
          if (std::abs(off) <= deg_to_rad(cfg.dead_zone_deg)) off = 0.0;
          T = (off / kPi) * (off / kPi);
        }
        EXPECT_NEAR(g.node_cost[static_cast<std::size_t>(k * N + j)],
                    cfg.alpha + cfg.beta * target.confidence * T, 1e-9)
            << trial << " " << k << " " << j;
        EXPECT_NEAR(earol::yaw::tracking_cost_fov(p, yaw, pt, deg_to_rad(cfg.dead_zone_deg), &vis),
                    T, 1e-12);
      }
    }
    EXPECT_GT(invisible, 0);  // the FOV matters in every trial (backward band sees no target)
  }
}

TEST(YawPlanner, FaceTargetBaselineTurnsTowardsTheTarget) {
  Config cfg;
  cfg.mode = earol::yaw::YawMode::kFaceTarget;
  YawPlanner planner(cfg);
  const Trajectory traj = Trajectory::hold(Eigen::Vector3d::Zero(), 5.0);
  const earol::TargetEstimate target =
      target_at(Eigen::Vector3d(-3, -0.1, 0), Eigen::Vector3d::Zero(), 0.0);
  YawRequest req;
  req.trajectory = &traj;
  req.yaw_rad = 3.0;  // the target's bearing is ≈ −3.108: reached across ±π, not the long way
  req.target = &target;
  const YawPlan plan = planner.plan(req);
  const double bearing = std::atan2(-0.1, -3.0);
  EXPECT_NEAR(angle_diff(plan.layer_yaws_rad.back(), bearing), 0.0, 1e-9);
  EXPECT_GT(plan.sample(0.1).yaw_unwrapped_rad, 3.0);  // turning positive, across +π
}

}  // namespace
