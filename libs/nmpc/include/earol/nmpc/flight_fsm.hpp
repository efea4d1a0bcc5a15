#pragma once
/// \file
/// The behaviour-regulated flight state machine of paper Fig. 1(D), as an explicit
/// transition table: each row is (from, to, guard); on every update the rows are scanned in
/// order and the first whose `from` matches the current mode and whose guard holds fires
/// (at most one transition per update). Safety rows come first:
///   NaN state                      → Failsafe  (from every mode)
///   odometry older than timeout    → Failsafe  (airborne modes)
///   plan/reference timeout         → Failsafe  (Mission, Track, Search)
///   odometry health lost           → Hover, and after `lost_hover_s` still lost → Land
///   degenerate odometry            → no transition: keep flying, `caution` and a reduced
///                                    speed scale (never land for that alone)
///   target lost for target_lost_s  → Search; seen again → Track; search timeout → Mission
/// Search is a mode of its own (the "target lost → search").

#include <Eigen/Core>
#include <array>
#include <limits>

#include "earol/core/odometry_state.hpp"
#include "earol/nmpc/config.hpp"

namespace earol::nmpc {

enum class FlightMode { kIdle, kTakeoff, kHover, kMission, kTrack, kSearch, kLand, kFailsafe };

const char* to_string(FlightMode mode);

/// The guards of the table.
enum class Guard {
  kStateInvalid,      ///< position, velocity or attitude not finite
  kStateTimeout,      ///< now − odometry stamp > state_timeout_s
  kCommandTimeout,    ///< now − last reference > command_timeout_s
  kOdometryLost,      ///< health == kLost
  kLostTooLong,       ///< health == kLost for ≥ lost_hover_s
  kTakeoffRequested,  ///< take-off requested and odometry usable
  kTakeoffReached,    ///< within tolerance of the take-off point and settled
  kMissionRequested,  ///< mission requested, odometry usable
  kMissionComplete,   ///< the mission reports completion
  kTargetVisible,     ///< the tracker sees the target
  kTargetLost,        ///< target unseen for ≥ target_lost_s
  kSearchTimeout,     ///< in Search for ≥ search_timeout_s
  kLandRequested,     ///< land requested
  kLanded,            ///< near the take-off height, settled, state valid
};

const char* to_string(Guard guard);

constexpr std::size_t kTransitionCount = 36;

struct Transition {
  FlightMode from;
  FlightMode to;
  Guard guard;
};

/// What the supervisor knows at one instant.
struct FsmInput {
  double now_s = 0.0;          ///< supervisor clock [s]
  double state_stamp_s = 0.0;  ///< odometry stamp [s]
  bool state_finite = false;
  OdometryHealth health = OdometryHealth::kInitializing;
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();
  double last_reference_s = -std::numeric_limits<double>::infinity();  ///< last plan [s]
  bool takeoff_requested = false;
  bool mission_requested = false;
  bool mission_complete = false;
  bool land_requested = false;
  bool target_visible = false;

  /// Fill the state fields from an odometry estimate.
  static FsmInput from_odometry(const OdometryState& odometry, double now_s);
};

struct FsmOutput {
  FlightMode mode = FlightMode::kIdle;
  FlightMode previous = FlightMode::kIdle;
  bool changed = false;
  Guard reason = Guard::kStateInvalid;  ///< guard that fired (meaningful when changed)
  bool caution = false;                 ///< odometry degenerate: fly carefully
  double speed_scale = 1.0;             ///< scale for planned speeds [-]
  /// Where Takeoff climbs to, where Hover holds, where Land and Failsafe descend above [m].
  Eigen::Vector3d hold_position_world = Eigen::Vector3d::Zero();
};

class FlightFsm {
 public:
  explicit FlightFsm(const FsmConfig& config = {});

  /// Scan the table once and apply at most one transition.
  FsmOutput update(const FsmInput& input);

  FlightMode mode() const { return mode_; }
  /// Back to Idle (operator reset after a failsafe).
  void reset();

  /// The transition table, in evaluation order.
  static const std::array<Transition, kTransitionCount>& table();

  /// Whether `guard` holds for `input` in the current mode's context (exposed for tests).
  bool guard_holds(Guard guard, const FsmInput& input) const;

 private:
  void enter(FlightMode mode, const FsmInput& input);

  FsmConfig config_;
  FlightMode mode_ = FlightMode::kIdle;
  double mode_entered_s_ = 0.0;
  double lost_since_s_ = std::numeric_limits<double>::quiet_NaN();
  double target_last_seen_s_ = -std::numeric_limits<double>::infinity();
  Eigen::Vector3d takeoff_point_world_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d hold_position_world_ = Eigen::Vector3d::Zero();
};

}  // namespace earol::nmpc
