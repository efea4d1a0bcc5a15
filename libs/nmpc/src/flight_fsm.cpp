#include "earol/nmpc/flight_fsm.hpp"

#include <cmath>

namespace earol::nmpc {
namespace {

using M = FlightMode;
using G = Guard;

// The table, in evaluation order: safety first, then operator requests, then the mission
// flow. One row per (from, to, guard).
constexpr std::array<Transition, kTransitionCount> kTable{{
    // A state that is not a number cannot be flown on, whatever the mode.
    {M::kIdle, M::kFailsafe, G::kStateInvalid},
    {M::kTakeoff, M::kFailsafe, G::kStateInvalid},
    {M::kHover, M::kFailsafe, G::kStateInvalid},
    {M::kMission, M::kFailsafe, G::kStateInvalid},
    {M::kTrack, M::kFailsafe, G::kStateInvalid},
    {M::kSearch, M::kFailsafe, G::kStateInvalid},
    {M::kLand, M::kFailsafe, G::kStateInvalid},
    // Stale odometry while airborne.
    {M::kTakeoff, M::kFailsafe, G::kStateTimeout},
    {M::kHover, M::kFailsafe, G::kStateTimeout},
    {M::kMission, M::kFailsafe, G::kStateTimeout},
    {M::kTrack, M::kFailsafe, G::kStateTimeout},
    {M::kSearch, M::kFailsafe, G::kStateTimeout},
    {M::kLand, M::kFailsafe, G::kStateTimeout},
    // The planner went silent while its plan is being flown.
    {M::kMission, M::kFailsafe, G::kCommandTimeout},
    {M::kTrack, M::kFailsafe, G::kCommandTimeout},
    {M::kSearch, M::kFailsafe, G::kCommandTimeout},
    // Odometry health lost: stop and hover, then land if it does not come back.
    {M::kTakeoff, M::kHover, G::kOdometryLost},
    {M::kMission, M::kHover, G::kOdometryLost},
    {M::kTrack, M::kHover, G::kOdometryLost},
    {M::kSearch, M::kHover, G::kOdometryLost},
    {M::kHover, M::kLand, G::kLostTooLong},
    // Operator land request.
    {M::kTakeoff, M::kLand, G::kLandRequested},
    {M::kHover, M::kLand, G::kLandRequested},
    {M::kMission, M::kLand, G::kLandRequested},
    {M::kTrack, M::kLand, G::kLandRequested},
    {M::kSearch, M::kLand, G::kLandRequested},
    // Mission flow.
    {M::kIdle, M::kTakeoff, G::kTakeoffRequested},
    {M::kTakeoff, M::kHover, G::kTakeoffReached},
    {M::kHover, M::kMission, G::kMissionRequested},
    {M::kMission, M::kHover, G::kMissionComplete},
    {M::kMission, M::kTrack, G::kTargetVisible},
    {M::kTrack, M::kSearch, G::kTargetLost},
    {M::kSearch, M::kTrack, G::kTargetVisible},
    {M::kSearch, M::kMission, G::kSearchTimeout},
    {M::kLand, M::kIdle, G::kLanded},
    {M::kFailsafe, M::kIdle, G::kLanded},
}};

bool usable(OdometryHealth h) {
  return h == OdometryHealth::kOk || h == OdometryHealth::kDegenerate;
}

}  // namespace

const char* to_string(FlightMode mode) {
  switch (mode) {
    case M::kIdle:
      return "idle";
    case M::kTakeoff:
      return "takeoff";
    case M::kHover:
      return "hover";
    case M::kMission:
      return "mission";
    case M::kTrack:
      return "track";
    case M::kSearch:
      return "search";
    case M::kLand:
      return "land";
    case M::kFailsafe:
      return "failsafe";
  }
  return "unknown";
}

const char* to_string(Guard guard) {
  switch (guard) {
    case G::kStateInvalid:
      return "state_invalid";
    case G::kStateTimeout:
      return "state_timeout";
    case G::kCommandTimeout:
      return "command_timeout";
    case G::kOdometryLost:
      return "odometry_lost";
    case G::kLostTooLong:
      return "odometry_lost_too_long";
    case G::kTakeoffRequested:
      return "takeoff_requested";
    case G::kTakeoffReached:
      return "takeoff_reached";
    case G::kMissionRequested:
      return "mission_requested";
    case G::kMissionComplete:
      return "mission_complete";
    case G::kTargetVisible:
      return "target_visible";
    case G::kTargetLost:
      return "target_lost";
    case G::kSearchTimeout:
      return "search_timeout";
    case G::kLandRequested:
      return "land_requested";
    case G::kLanded:
      return "landed";
  }
  return "unknown";
}

FsmInput FsmInput::from_odometry(const OdometryState& odometry, double now_s) {
  FsmInput in;
  in.now_s = now_s;
  in.state_stamp_s = odometry.stamp_s;
  in.p_world = odometry.T_world_body.translation();
  in.v_world = odometry.v_world;
  in.health = odometry.health;
  in.state_finite = in.p_world.allFinite() && in.v_world.allFinite() &&
                    odometry.T_world_body.linear().allFinite() && std::isfinite(odometry.stamp_s);
  return in;
}

const std::array<Transition, kTransitionCount>& FlightFsm::table() { return kTable; }

FlightFsm::FlightFsm(const FsmConfig& config) : config_(config) { config_.validate(); }

void FlightFsm::reset() {
  mode_ = M::kIdle;
  mode_entered_s_ = 0.0;
  lost_since_s_ = std::numeric_limits<double>::quiet_NaN();
  target_last_seen_s_ = -std::numeric_limits<double>::infinity();
}

bool FlightFsm::guard_holds(Guard guard, const FsmInput& in) const {
  const bool settled = in.state_finite && in.v_world.norm() < config_.arrive_speed_mps;
  switch (guard) {
    case G::kStateInvalid:
      return !in.state_finite;
    case G::kStateTimeout:
      return !(in.now_s - in.state_stamp_s <= config_.state_timeout_s);
    case G::kCommandTimeout:
      return !(in.now_s - in.last_reference_s <= config_.command_timeout_s);
    case G::kOdometryLost:
      return in.health == OdometryHealth::kLost;
    case G::kLostTooLong:
      return in.health == OdometryHealth::kLost && std::isfinite(lost_since_s_) &&
             in.now_s - lost_since_s_ >= config_.lost_hover_s;
    case G::kTakeoffRequested:
      return in.takeoff_requested && in.state_finite && usable(in.health);
    case G::kTakeoffReached:
      return settled && (in.p_world - hold_position_world_).norm() < config_.arrive_tolerance_m;
    case G::kMissionRequested:
      return in.mission_requested && in.state_finite && usable(in.health);
    case G::kMissionComplete:
      return in.mission_complete;
    case G::kTargetVisible:
      return in.target_visible;
    case G::kTargetLost:
      return !in.target_visible && in.now_s - target_last_seen_s_ >= config_.target_lost_s;
    case G::kSearchTimeout:
      return in.now_s - mode_entered_s_ >= config_.search_timeout_s;
    case G::kLandRequested:
      return in.land_requested;
    case G::kLanded:
      return settled && in.p_world.z() - takeoff_point_world_.z() <= config_.landed_height_m;
  }
  return false;
}

void FlightFsm::enter(FlightMode mode, const FsmInput& in) {
  const bool have_position = in.state_finite;
  switch (mode) {
    case M::kTakeoff:
      takeoff_point_world_ = in.p_world;
      hold_position_world_ = in.p_world + Eigen::Vector3d(0.0, 0.0, config_.takeoff_height_m);
      break;
    case M::kHover:
    case M::kLand:
    case M::kFailsafe:
      // Hold (or descend above) where the vehicle is; with no finite state keep the last.
      if (have_position) hold_position_world_ = in.p_world;
      break;
    default:
      break;
  }
  mode_ = mode;
  mode_entered_s_ = in.now_s;
}

FsmOutput FlightFsm::update(const FsmInput& in) {
  // Timers the guards read.
  if (in.health == OdometryHealth::kLost) {
    if (!std::isfinite(lost_since_s_)) lost_since_s_ = in.now_s;
  } else {
    lost_since_s_ = std::numeric_limits<double>::quiet_NaN();
  }
  if (in.target_visible) target_last_seen_s_ = in.now_s;
  if (mode_ == M::kIdle && in.state_finite) takeoff_point_world_ = in.p_world;

  FsmOutput out;
  out.previous = mode_;
  for (const Transition& row : kTable) {
    if (row.from != mode_ || !guard_holds(row.guard, in)) continue;
    enter(row.to, in);
    out.changed = true;
    out.reason = row.guard;
    break;
  }
  out.mode = mode_;
  out.caution = in.health == OdometryHealth::kDegenerate;
  out.speed_scale = out.caution ? config_.caution_speed_scale : 1.0;
  out.hold_position_world = hold_position_world_;
  return out;
}

}  // namespace earol::nmpc
