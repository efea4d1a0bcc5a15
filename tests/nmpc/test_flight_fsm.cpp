// The flight state machine, transition by transition: for every row of the table, drive
// the machine into the row's `from` mode, check that the nominal input keeps it there, then
// make the row's guard true and check that exactly that transition fires. Plus the
// behaviours the issue names (degenerate never lands, lost → hover → land, NaN → Failsafe).
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "earol/nmpc/flight_fsm.hpp"

namespace earol::nmpc {
namespace {

constexpr double kGroundZ = 0.15;

struct Driver {
  FsmConfig config;
  FlightFsm fsm{config};
  double t = 10.0;
  Eigen::Vector3d takeoff_target{0.0, 0.0, kGroundZ + 1.0};

  /// The input that keeps the current mode: fresh state, fresh plan, vehicle where the mode
  /// expects it, target visible only while tracking.
  FsmInput nominal() const {
    FsmInput in;
    in.now_s = t;
    in.state_stamp_s = t;
    in.state_finite = true;
    in.health = OdometryHealth::kOk;
    in.last_reference_s = t;
    in.p_world = fsm.mode() == FlightMode::kIdle ? Eigen::Vector3d(0, 0, kGroundZ)
                                                 : Eigen::Vector3d(0.5, 0.0, kGroundZ + 0.6);
    in.target_visible = fsm.mode() == FlightMode::kTrack;
    return in;
  }

  FsmOutput step(const FsmInput& in) {
    t = in.now_s;
    return fsm.update(in);
  }

  void expect_mode(FlightMode m) const { ASSERT_EQ(fsm.mode(), m) << to_string(fsm.mode()); }

  void go_to(FlightMode target) {
    FsmInput in = nominal();
    switch (target) {
      case FlightMode::kIdle:
        return;
      case FlightMode::kTakeoff:
        in.takeoff_requested = true;
        step(in);
        return expect_mode(FlightMode::kTakeoff);
      case FlightMode::kHover:
        go_to(FlightMode::kTakeoff);
        in = nominal();
        in.now_s += 0.1;
        in.state_stamp_s = in.last_reference_s = in.now_s;
        in.p_world = takeoff_target;
        step(in);
        return expect_mode(FlightMode::kHover);
      case FlightMode::kMission:
        go_to(FlightMode::kHover);
        in = nominal();
        in.mission_requested = true;
        step(in);
        return expect_mode(FlightMode::kMission);
      case FlightMode::kTrack:
        go_to(FlightMode::kMission);
        in = nominal();
        in.target_visible = true;
        step(in);
        return expect_mode(FlightMode::kTrack);
      case FlightMode::kSearch:
        go_to(FlightMode::kTrack);
        in = nominal();
        in.target_visible = false;
        in.now_s += config.target_lost_s + 0.01;
        in.state_stamp_s = in.last_reference_s = in.now_s;
        step(in);
        return expect_mode(FlightMode::kSearch);
      case FlightMode::kLand:
        go_to(FlightMode::kHover);
        in = nominal();
        in.land_requested = true;
        step(in);
        return expect_mode(FlightMode::kLand);
      case FlightMode::kFailsafe:
        go_to(FlightMode::kHover);
        in = nominal();
        in.state_finite = false;
        in.p_world.setConstant(std::nan(""));
        step(in);
        return expect_mode(FlightMode::kFailsafe);
    }
  }
};

/// An input that makes `guard` true from the nominal one (time advanced where the guard is a
/// duration). Guards that need a history get it first.
FsmInput trigger(Driver& d, Guard guard) {
  FsmInput in = d.nominal();
  const auto advance = [&in](double dt) {
    in.now_s += dt;
    in.state_stamp_s = in.last_reference_s = in.now_s;
  };
  switch (guard) {
    case Guard::kStateInvalid:
      in.state_finite = false;
      in.p_world.setConstant(std::nan(""));
      break;
    case Guard::kStateTimeout:
      in.state_stamp_s = in.now_s - 2.0 * d.config.state_timeout_s;
      break;
    case Guard::kCommandTimeout:
      in.last_reference_s = in.now_s - 2.0 * d.config.command_timeout_s;
      break;
    case Guard::kOdometryLost:
      in.health = OdometryHealth::kLost;
      break;
    case Guard::kLostTooLong: {
      FsmInput first = in;
      first.health = OdometryHealth::kLost;
      d.step(first);
      EXPECT_EQ(d.fsm.mode(), FlightMode::kHover) << "hover first, then land";
      in = first;
      advance(d.config.lost_hover_s + 0.01);
      break;
    }
    case Guard::kTakeoffRequested:
      in.takeoff_requested = true;
      break;
    case Guard::kTakeoffReached:
      in.p_world = d.takeoff_target;
      break;
    case Guard::kMissionRequested:
      in.mission_requested = true;
      break;
    case Guard::kMissionComplete:
      in.mission_complete = true;
      break;
    case Guard::kTargetVisible:
      in.target_visible = true;
      break;
    case Guard::kTargetLost:
      in.target_visible = false;
      advance(d.config.target_lost_s + 0.01);
      break;
    case Guard::kSearchTimeout:
      advance(d.config.search_timeout_s + 0.01);
      break;
    case Guard::kLandRequested:
      in.land_requested = true;
      break;
    case Guard::kLanded:
      in.p_world = Eigen::Vector3d(0.5, 0.0, kGroundZ + 0.05);
      break;
  }
  return in;
}

/// The transitions the supervisor must have, written out here independently of the
/// library's table (a row dropped from the table, or one the machine does not act on, fails).
std::vector<Transition> expected_transitions() {
  using M = FlightMode;
  using G = Guard;
  std::vector<Transition> rows;
  const M airborne[] = {M::kTakeoff, M::kHover, M::kMission, M::kTrack, M::kSearch, M::kLand};
  rows.push_back({M::kIdle, M::kFailsafe, G::kStateInvalid});
  for (M m : airborne) rows.push_back({m, M::kFailsafe, G::kStateInvalid});
  for (M m : airborne) rows.push_back({m, M::kFailsafe, G::kStateTimeout});
  for (M m : {M::kMission, M::kTrack, M::kSearch})
    rows.push_back({m, M::kFailsafe, G::kCommandTimeout});
  for (M m : {M::kTakeoff, M::kMission, M::kTrack, M::kSearch})
    rows.push_back({m, M::kHover, G::kOdometryLost});
  rows.push_back({M::kHover, M::kLand, G::kLostTooLong});
  for (M m : {M::kTakeoff, M::kHover, M::kMission, M::kTrack, M::kSearch})
    rows.push_back({m, M::kLand, G::kLandRequested});
  rows.push_back({M::kIdle, M::kTakeoff, G::kTakeoffRequested});
  rows.push_back({M::kTakeoff, M::kHover, G::kTakeoffReached});
  rows.push_back({M::kHover, M::kMission, G::kMissionRequested});
  rows.push_back({M::kMission, M::kHover, G::kMissionComplete});
  rows.push_back({M::kMission, M::kTrack, G::kTargetVisible});
  rows.push_back({M::kTrack, M::kSearch, G::kTargetLost});
  rows.push_back({M::kSearch, M::kTrack, G::kTargetVisible});
  rows.push_back({M::kSearch, M::kMission, G::kSearchTimeout});
  rows.push_back({M::kLand, M::kIdle, G::kLanded});
  rows.push_back({M::kFailsafe, M::kIdle, G::kLanded});
  return rows;
}

std::string describe(const Transition& row) {
  return std::string(to_string(row.from)) + " -> " + to_string(row.to) + " on " +
         to_string(row.guard);
}

TEST(FlightFsm, EveryRowOfTheTableFires) {
  const std::vector<Transition> expected = expected_transitions();
  ASSERT_EQ(expected.size(), 36u);
  // The library's table holds exactly the expected rows, each (from, guard) once.
  std::set<std::string> expected_rows, table_rows;
  std::set<std::pair<int, int>> covered;
  for (const Transition& row : expected) expected_rows.insert(describe(row));
  for (const Transition& row : FlightFsm::table()) {
    table_rows.insert(describe(row));
    EXPECT_TRUE(covered.insert({static_cast<int>(row.from), static_cast<int>(row.guard)}).second)
        << "duplicate (from, guard) row: " << describe(row);
    EXPECT_EQ(expected_rows.count(describe(row)), 1u) << "unexpected row " << describe(row);
  }
  for (const std::string& row : expected_rows)
    EXPECT_EQ(table_rows.count(row), 1u) << "missing row " << row;
  // Each expected transition fires on the machine itself.
  for (const Transition& row : expected) {
    Driver d;
    d.go_to(row.from);
    d.t += 0.05;
    // The nominal input does not move the machine.
    const FsmOutput stay = d.step(d.nominal());
    EXPECT_FALSE(stay.changed) << to_string(row.from) << " left on nominal input via "
                               << to_string(stay.reason);
    const FsmOutput out = d.step(trigger(d, row.guard));
    EXPECT_TRUE(out.changed) << describe(row);
    EXPECT_EQ(out.mode, row.to) << describe(row) << " went to " << to_string(out.mode);
    EXPECT_EQ(out.reason, row.guard) << describe(row);
  }
}

TEST(FlightFsm, NanStateGoesToFailsafeFromEveryMode) {
  for (const FlightMode m :
       {FlightMode::kIdle, FlightMode::kTakeoff, FlightMode::kHover, FlightMode::kMission,
        FlightMode::kTrack, FlightMode::kSearch, FlightMode::kLand}) {
    Driver d;
    d.go_to(m);
    OdometryState odo;
    odo.stamp_s = d.t;
    odo.health = OdometryHealth::kOk;
    odo.v_world.x() = std::nan("");
    FsmInput in = FsmInput::from_odometry(odo, d.t);
    in.last_reference_s = d.t;
    EXPECT_FALSE(in.state_finite);
    EXPECT_EQ(d.step(in).mode, FlightMode::kFailsafe) << "from " << to_string(m);
  }
}

TEST(FlightFsm, DegenerateOdometryKeepsFlyingWithCaution) {
  Driver d;
  d.go_to(FlightMode::kMission);
  for (int i = 0; i < 600; ++i) {  // one minute at 10 Hz
    FsmInput in = d.nominal();
    in.now_s = d.t + 0.1;
    in.state_stamp_s = in.last_reference_s = in.now_s;
    in.health = OdometryHealth::kDegenerate;
    const FsmOutput out = d.step(in);
    ASSERT_EQ(out.mode, FlightMode::kMission) << "at step " << i;
    EXPECT_TRUE(out.caution);
    EXPECT_DOUBLE_EQ(out.speed_scale, d.config.caution_speed_scale);
  }
  FsmInput ok = d.nominal();
  EXPECT_FALSE(d.step(ok).caution);
}

TEST(FlightFsm, LostOdometryHoversThenLandsAndRecoveryCancelsTheLanding) {
  Driver d;
  d.go_to(FlightMode::kMission);
  FsmInput in = d.nominal();
  in.health = OdometryHealth::kLost;
  EXPECT_EQ(d.step(in).mode, FlightMode::kHover);
  // Recovered before lost_hover_s: the timer restarts, no landing.
  in.now_s += 0.5 * d.config.lost_hover_s;
  in.state_stamp_s = in.last_reference_s = in.now_s;
  in.health = OdometryHealth::kOk;
  EXPECT_EQ(d.step(in).mode, FlightMode::kHover);
  in.health = OdometryHealth::kLost;
  in.now_s += 0.1;
  in.state_stamp_s = in.now_s;
  EXPECT_EQ(d.step(in).mode, FlightMode::kHover);  // lost again: timer restarts here
  in.now_s += 0.9 * d.config.lost_hover_s;
  in.state_stamp_s = in.now_s;
  EXPECT_EQ(d.step(in).mode, FlightMode::kHover) << "lost timer must restart after recovery";
  in.now_s += 0.15 * d.config.lost_hover_s;
  in.state_stamp_s = in.now_s;
  const FsmOutput out = d.step(in);
  EXPECT_EQ(out.mode, FlightMode::kLand);
  EXPECT_EQ(out.reason, Guard::kLostTooLong);
}

TEST(FlightFsm, TakeoffTargetIsAboveTheTakeoffPointAndHoverHoldsWhereItIs) {
  Driver d;
  FsmInput in = d.nominal();
  in.p_world = Eigen::Vector3d(2.0, -1.0, kGroundZ);
  in.takeoff_requested = true;
  const FsmOutput out = d.step(in);
  EXPECT_EQ(out.mode, FlightMode::kTakeoff);
  EXPECT_TRUE(out.hold_position_world.isApprox(
      Eigen::Vector3d(2.0, -1.0, kGroundZ + d.config.takeoff_height_m)));
  // Lost during take-off: hover where it is.
  in = d.nominal();
  in.p_world = Eigen::Vector3d(2.0, -1.0, kGroundZ + 0.4);
  in.health = OdometryHealth::kLost;
  const FsmOutput hover = d.step(in);
  EXPECT_EQ(hover.mode, FlightMode::kHover);
  EXPECT_TRUE(hover.hold_position_world.isApprox(in.p_world));
}

TEST(FlightFsm, IdleIgnoresTakeoffWithoutUsableOdometry) {
  Driver d;
  FsmInput in = d.nominal();
  in.takeoff_requested = true;
  in.health = OdometryHealth::kInitializing;
  EXPECT_EQ(d.step(in).mode, FlightMode::kIdle);
  in.health = OdometryHealth::kLost;
  EXPECT_EQ(d.step(in).mode, FlightMode::kIdle);
}

TEST(FlightFsm, ConfigValidation) {
  FsmConfig c;
  c.landed_height_m = 2.0;  // above the take-off height
  EXPECT_THROW(FlightFsm{c}, Error);
  c = FsmConfig{};
  c.state_timeout_s = 0.0;
  EXPECT_THROW(FlightFsm{c}, Error);
}

}  // namespace
}  // namespace earol::nmpc
