// The YawPlanner facade: the paper's limiting cases (β = 1 tracks, α = 1 explores, γ = 1
// holds), the dead zone, the yaw-rate limit, fallbacks, bad input and the baselines.
#include <gtest/gtest.h>

#include <random>

#include "earol/yaw/angles.hpp"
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
  YawPlanner planner(weights(0.0, 0.0, 1.0));
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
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
    for (double y : plan.layer_yaws_rad) EXPECT_NEAR(angle_diff(y, req.yaw_rad), 0.0, 1e-9);
    EXPECT_NEAR(plan.cost, 0.0, 1e-12);
  }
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

TEST(YawPlanner, FlightViewKeepsTheWayAheadInViewOverATargetBehind) {
  // Flying +x at 1 m/s, the target 5 m behind: the paper's cost turns the yaw towards it at
  // the rate limit; the flight-view term stops it at the view limit (90° off the velocity).
  const Trajectory traj = constant_velocity(Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 0, 0), 5.0);
  const earol::TargetEstimate target =
      target_at(Eigen::Vector3d(-5, 0.5, 0), Eigen::Vector3d::Zero(), 0.0);
  YawRequest req;
  req.trajectory = &traj;
  req.yaw_rad = 0.0;
  req.target = &target;
  Config cfg = weights(0.0, 0.9, 0.1);
  YawPlan plain = YawPlanner(cfg).plan(req);
  ASSERT_EQ(plain.status, YawPlan::Status::kOk) << plain.message;
  EXPECT_GT(std::abs(plain.layer_yaws_rad.back()), deg_to_rad(95.0));  // turned past 90°
  cfg.flight_view_deg = 90.0;
  cfg.flight_view_weight = 1.0;
  YawPlan viewed = YawPlanner(cfg).plan(req);
  ASSERT_EQ(viewed.status, YawPlan::Status::kOk) << viewed.message;
  double max_off = 0.0;
  for (double y : viewed.layer_yaws_rad) max_off = std::max(max_off, std::abs(angle_diff(y, 0.0)));
  EXPECT_LE(max_off, deg_to_rad(90.0 + cfg.yaw_resolution_deg));
  EXPECT_GT(max_off, deg_to_rad(45.0));  // still turns towards the target within the limit
  // Facing backwards with nothing else to gain, the term turns the yaw towards the velocity.
  req.target = nullptr;
  req.yaw_rad = kPi;
  viewed = YawPlanner(cfg).plan(req);
  ASSERT_EQ(viewed.status, YawPlan::Status::kOk) << viewed.message;
  EXPECT_LE(std::abs(angle_diff(viewed.layer_yaws_rad.back(), 0.0)), deg_to_rad(90.0 + cfg.yaw_resolution_deg));
  // Hovering (below min_speed_mps) the term is inactive.
  const Trajectory hover = Trajectory::hold(Eigen::Vector3d::Zero(), 5.0);
  req.trajectory = &hover;
  viewed = YawPlanner(cfg).plan(req);
  for (double y : viewed.layer_yaws_rad) EXPECT_NEAR(angle_diff(y, kPi), 0.0, 1e-9);
  // Bad values are named.
  cfg.flight_view_deg = 0.0;
  EXPECT_NE(cfg.problem().find("flight_view_deg"), std::string::npos);
  cfg.flight_view_deg = 90.0;
  cfg.flight_view_weight = -1.0;
  EXPECT_NE(cfg.problem().find("flight_view_weight"), std::string::npos);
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
