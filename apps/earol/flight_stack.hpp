#pragma once
/// \file
/// The closed-loop flight stack of `earol sim` (docs/design.md data flow): the simulator's vehicle
/// and sensors, the odometry, the planning maps, the target tracker, the planner, the yaw
/// planner, the controller and the flight state machine, wired together at their rates:
///   simulator 1 kHz · IMU 200 Hz · LiDAR 10 Hz · control 50 Hz · replanning 5 Hz.
/// Only wiring lives here; every algorithm is in a library. Control runs on the estimate,
/// never on ground truth, which is recorded for evaluation only.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "earol/core/platform.hpp"
#include "earol/io/tum.hpp"
#include "earol/tracking/ring_detector.hpp"

namespace earol::app {

/// What `earol sim` runs.
struct FlightStackConfig {
  std::string world = "maze";        ///< built-in world
  std::string mission = "explore";   ///< explore | track
  std::uint64_t seed = 1;            ///< drives every random choice of the run
  std::string controller = "nmpc";   ///< nmpc | geometric
  std::string yaw_mode = "perception";  ///< perception | differential
  bool yaw_fov_occlusion = false;        ///< yaw::Config::fov_occlusion (the FOV entropy's depth buffer)
  /// Fixed route, perception yaw only: the exploration term scores the expected gain of the
  /// bench's observable cells in the true line of sight (an upper bound for experiments; it
  /// knows the world).
  bool yaw_oracle = false;
  std::string estimator = "lio";     ///< lio | truth (truth: debugging only, reported)
  double cruise_speed_mps = 1.0;     ///< planner's v_max [m/s]
  /// The local goal stops short of the first space along the route that is neither observed
  /// free nor in the sensor's view right now, so the vehicle never commits to space it has not
  /// seen (a wall behind a maze corner). Over open terrain, where beams into the air return
  /// nothing and carve no free space, it holds the vehicle back: `earol sim` turns it off for
  /// `outdoor` (per-world default) and the route then ends at the local map's edge.
  bool goal_in_known_free = true;
  double max_accel_mps2 = 2.0;       ///< planner's a_max [m/s²]
  /// The paper's tracking experiment (docs/paper-notes.md "Tracking experiment"): the route through
  /// the mission goals is planned once before take-off on the true world (the experimenter's
  /// map) and flown as a fixed position reference from route_start_s on, so that two runs that
  /// differ only in their yaw source fly the same positions at the same times, with the target
  /// moving the same way in time. The odometry stays in the loop; there is no replanning.
  bool fixed_route = false;
  double route_start_s = 7.0;        ///< absolute time the fixed route starts [s]
  /// Track mission only: put the target vehicle in the world (false: the same flight without
  /// it, for counting phantom tracks).
  bool with_target = true;
  double rest_s = 2.0;               ///< on the ground before take-off (odometry init) [s]
  double max_time_s = 240.0;         ///< give up after this much simulated time [s]
  double lidar_dropout_at_s = -1.0;  ///< inject a LiDAR dropout at this time (< 0: none) [s]
  double lidar_dropout_s = 2.0;      ///< its length [s]
  double imu_gap_at_s = -1.0;        ///< inject an IMU gap at this time (< 0: none) [s]
  double imu_gap_s = 0.3;            ///< its length [s]
  /// No LiDAR update of the odometry for this long → the supervisor treats the odometry as
  /// lost (IMU-only propagation drifts): the FSM hovers, lands after its lost_hover_s [s].
  double lidar_timeout_s = 0.5;
  /// Fixed work per control step (the NMPC runs its iteration count, no wall-clock budget),
  /// so that a run is a function of its seed alone, whatever the load of the machine.
  bool deterministic = true;
  VehicleConfig vehicle;             ///< platform, IMU, LiDAR (config/platform.yaml)

  void validate() const;
};

/// Wall-clock accounting of one module.
struct ModuleTiming {
  std::size_t calls = 0;
  double total_ms = 0.0;
  double max_ms = 0.0;
};

/// One recorded event of the flight (state-machine transitions, injected failures, ...).
struct FlightEvent {
  double t_s = 0.0;
  std::string what;
};

struct FlightSummary {
  bool success = false;           ///< mission completed, landed, no collision
  bool interrupted = false;       ///< stopped early (Ctrl-C)
  std::string end_reason;
  int collisions = 0;             ///< airborne contacts with the true geometry
  double min_clearance_m = 0.0;   ///< min distance of the airframe to the true geometry (airborne)
  double ate_rmse_m = 0.0;
  double z_drift_max_m = 0.0;
  double realtime_factor = 0.0;   ///< simulated time / wall time
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  double path_length_m = 0.0;
  double max_body_rate_rads = 0.0;  ///< max |ω| of the true vehicle on the mission (not take-off or landing)
  int goals_reached = 0;
  int goals_total = 0;
  int replans = 0;
  int degenerate_scans = 0;
  std::string final_mode;
  // Tracking metrics (docs/paper-notes.md "Tracking error"): from the run's first true acquisition,
  // over the control steps with the ring in line of sight and within the modelled range.
  double tracking_cumulative_deg = 0.0;   ///< Σ angle of the target off the FOV centre
  double tracking_max_deg = 0.0;          ///< max angle off the FOV centre
  double tracking_visible_pct = 0.0;      ///< of those steps, the tilted MID360 sees the target
  double tracking_t_sum = 0.0;            ///< Σ T(ψ) = Σ (offset/π)² outside the 10° dead zone (EAROL Eq. (T))
  double tracking_mean_deg = 0.0;         ///< mean angle off the FOV centre
  long tracking_steps = 0;                ///< control steps counted in the tracking metrics
  double ring_detected_pct = 0.0;         ///< LiDAR frames in which the ring detector found it
  double ring_false_detection_pct = 0.0;  ///< of those, detections > 0.5 m from the true ring (evaluation)
  // Detection and tracking against the simulator's labels (track mission; docs/paper-notes.md
  // "Tracking error"). A frame is positive when the ring is in line of sight of the sensor
  // (a ray cast against the true world), within the detector's modelled range and got at
  // least the returns the detector's sensor model requires at its range.
  long ring_frames_positive = 0;          ///< positive frames
  long ring_frames_detected = 0;          ///< positive frames with a true detection
  long ring_detections_true = 0;          ///< detections within 0.5 m of the true ring centre
  long ring_detections_total = 0;         ///< all detections (every candidate of every frame)
  int tracks_confirmed = 0;               ///< confirmed tracks reported (births of the reported track)
  int phantom_tracks_confirmed = 0;       ///< of those, confirmed while > 1 m from the true ring (or with no target)
  double first_line_of_sight_s = -1.0;    ///< first frame positive (< 0: never) [s]
  double first_true_track_s = -1.0;       ///< first reported track within 1 m of the true ring (< 0: never) [s]
  double acquire_latency_s = -1.0;        ///< first_true_track_s − first_line_of_sight_s (< 0: not acquired) [s]
  // The tracking metrics of the paper's experiment, from this run's first true acquisition,
  // over control steps with the ring in line of sight and within the detector's modelled range.
  double tracking_line_of_sight_pct = 0.0;  ///< such steps / all steps after acquisition
  long entropy_observable_cells = 0;        ///< global cells some yaw could observe along the route
  long entropy_new_observed_cells = 0;      ///< of those, observed (no longer unknown) at the end
  double final_observable_entropy_bits = 0.0;  ///< Σ H over the observable cells at the end
  double mean_observable_entropy_bits = 0.0;   ///< its mean over the task steps (1 Hz samples)
  double final_global_entropy_bits = 0.0; ///< global map entropy at the end (fixed global grid)
  double mean_global_entropy_bits = 0.0;  ///< its mean over the task steps (1 Hz samples)
  int lidar_frames_dropped = 0;           ///< frames lost to an injected dropout
  int imu_samples_dropped = 0;            ///< samples lost to an injected gap
  int scans_dropped_no_imu = 0;           ///< scans not handed to the odometry (IMU gap over their span)
  int odometry_imu_gaps = 0;              ///< gaps the odometry itself detected
  double odometry_max_age_s = 0.0;        ///< largest age of the odometry state at a control step (airborne)
  double lidar_max_age_s = 0.0;           ///< largest time without a LiDAR update (airborne)
  std::map<std::string, ModuleTiming> timing;
  std::vector<FlightEvent> events;
};

/// Time series written next to the summary (for the plots and the paper report).
struct FlightLog {
  std::vector<io::TumPose> estimated;     ///< T_world_body from the odometry, 10 Hz
  std::vector<io::TumPose> ground_truth;  ///< T_world_body, 10 Hz
  std::vector<double> tracking_t_s, tracking_angle_deg;
  /// Per control step of tracking_t_s: the ring in line of sight and within the modelled range,
  /// and whether the reported track is the true target at that step.
  std::vector<std::uint8_t> tracking_line_of_sight, tracking_true_track;
  std::vector<double> observable_entropy_bits;  ///< per entropy sample (entropy_t_s)
  /// Per LiDAR frame of a track mission: the detector against the simulator's labels.
  struct RingFrame {
    double t_s = 0.0;
    double range_m = -1.0;        ///< sensor to true ring centre (< 0: no target) [m]
    int ring_returns = 0;         ///< returns labelled as the ring
    int required_returns = 0;     ///< what the detector's sensor model requires at that range
    bool line_of_sight = false;
    bool positive = false;        ///< in line of sight, in range, enough returns
    int true_detections = 0;      ///< detections within 0.5 m of the true ring
    int false_detections = 0;
    bool tracked = false;         ///< a track is reported
    bool true_track = false;      ///< ... and it is the target (within 1 m)
    /// Positive frames without a true detection: what the detector made of the cluster whose
    /// bounding box holds most of the returns the simulator labels as the ring (its size and
    /// those returns), or "ring returns in no cluster" (ground, range crop, tiny fragments).
    std::string miss_reason;
    int miss_cluster_points = 0;
    int miss_ring_points = 0;
  };
  std::vector<RingFrame> ring_frames;
  /// Every detection of the ring detector, judged against the simulator's truth.
  struct RingDetectionLog {
    double t_s = 0.0;
    bool true_detection = false;        ///< within 0.5 m of the true ring centre
    tracking::RingDetection detection;  ///< the detector's own figures
  };
  std::vector<RingDetectionLog> ring_detections;
  std::vector<double> entropy_t_s, global_entropy_bits;
  std::vector<Eigen::Vector3f> map_points_world;  ///< downsampled global map
  std::vector<Eigen::Vector3d> goals_world;
  /// 2-D entropy images of the global grid (summed over heights, Fig. 5), one per entropy
  /// sample (1 Hz): t_s and the image's bits, row-major x + width·y.
  std::vector<double> entropy_image_t_s;
  std::vector<std::vector<double>> entropy_image_bits;
  int entropy_image_width = 0, entropy_image_height = 0;
  double entropy_image_resolution_m = 0.0, entropy_image_max_bits = 0.0;
  Eigen::Vector2d entropy_image_min_world = Eigen::Vector2d::Zero();
};

/// Run one mission. `progress(fraction, line)` is called a few times per simulated second;
/// `stop` (e.g. set by SIGINT) ends the run early with valid partial results.
FlightSummary run_flight(const FlightStackConfig& config, FlightLog& log,
                         const std::function<void(double, const std::string&)>& progress,
                         const std::atomic<bool>& stop);

}  // namespace earol::app
