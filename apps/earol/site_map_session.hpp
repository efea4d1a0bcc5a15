#pragma once
/// \file
/// `earol lio --save-map DIR` and `--load-map DIR` (issue 21): a site mapped by one run of the
/// odometry, saved as a lio::SiteMap, and a later run that starts in it.
///
/// Saving: along the run, a keyframe every `keyframe_m` metres or `keyframe_deg` degrees of
/// heading; its cloud is the odometry's last `scans_per_cloud` deskewed, downsampled scans
/// (what entered its map) in the keyframe's body frame, and every keyframe cloud goes into the
/// site's matching map with its view directions. Consecutive keyframes are joined by odometry
/// edges of the pose graph. Everything is in the run's output frame (levelled world).
///
/// Loading: the site map is read, views of it are rendered at `virtual_headings` headings from
/// every keyframe position (lio::render_virtual_keyframes through yaw::MountVisibility), and
/// from the run's first scans in flight on, every `reloc_every_scans` scans the odometry's last
/// `scans_per_cloud` scans are given to lio::Relocalizer with the odometry's gravity. The
/// first accepted pose fixes T_site_world, the run's world frame in the site's; the odometry
/// continues in its own frame and every output pose is mapped into the site's through it.

#include <Eigen/Geometry>
#include <deque>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "earol/core/odometry_state.hpp"
#include "earol/core/platform.hpp"
#include "earol/lio/keyframe_db.hpp"
#include "earol/lio/map_file.hpp"
#include "earol/lio/odometry.hpp"
#include "earol/lio/relocalizer.hpp"
#include "earol/lio/run_recorder.hpp"
#include "earol/lio/virtual_views.hpp"
#include "earol/mapping/voxel_map.hpp"

namespace earol::app {

/// Parameters of saving and loading a site map in `earol lio`.
struct SiteMapSessionConfig {
  double keyframe_m = 1.0;     ///< keyframe spacing along the run [m]
  double keyframe_deg = 15.0;  ///< keyframe spacing in heading [deg]
  int scans_per_cloud = 5;     ///< odometry scans in a keyframe or query cloud
  int reloc_every_scans = 5;   ///< --load-map: a relocalization attempt every this many scans
  double min_height_m = 0.5;   ///< --load-map: attempts start this far above the start [m]
  int virtual_headings = lio::VirtualViewConfig{}.headings;  ///< rendered views per position
  /// --load-map: accepted relocalizations whose median gives T_site_world (one alone is off
  /// by a few centimetres)
  int relocalizations = 5;

  /// Throws earol::Error naming the offending field.
  void validate() const;
};

/// The relocalizer's parameters for a vehicle: its LiDAR origin in the body frame.
lio::RelocalizerConfig site_relocalizer_config(const Eigen::Isometry3d& T_body_lidar);

/// The last scans of the odometry in the world frame, and the cloud they make in a body frame.
class RecentScans {
 public:
  explicit RecentScans(int scans) : scans_(scans) {}
  void push(const std::vector<Eigen::Vector3d>& scan_world);
  bool full() const { return static_cast<int>(recent_.size()) >= scans_; }
  /// The scans' points in the body frame of T_world_body.
  std::vector<Eigen::Vector3d> cloud_body(const Eigen::Isometry3d& T_world_body) const;

 private:
  int scans_;
  std::deque<std::vector<Eigen::Vector3d>> recent_;
};

/// --save-map: keyframes, map points and odometry edges along a run.
class SiteMapRecorder {
 public:
  explicit SiteMapRecorder(const lio::RelocalizerConfig& reloc,
                           const SiteMapSessionConfig& config = {});
  /// One processed scan: its result, the state at its end and its points in the world frame
  /// (lio::Odometry::last_scan_world()). Scans that did not update the filter are skipped.
  void on_scan(const lio::ScanResult& r, const OdometryState& s,
               const std::vector<Eigen::Vector3d>& scan_world);
  std::size_t keyframes() const { return site_.keyframes.size(); }
  /// Writes DIR/earol_map.bin (lio::save_site_map). Throws earol::Error when there are fewer
  /// than two keyframes or the file cannot be written.
  void save(const std::string& dir) const;

 private:
  lio::RelocalizerConfig reloc_;
  SiteMapSessionConfig config_;
  lio::SiteMap site_;
  RecentScans recent_;
  bool have_last_ = false;
  Eigen::Isometry3d last_ = Eigen::Isometry3d::Identity();
};

/// --load-map: relocalization of a run in a saved site.
class SiteMapLocalizer {
 public:
  /// Reads DIR and renders the views (throws earol::Error for a missing or foreign map, or one
  /// saved with other descriptor parameters).
  SiteMapLocalizer(const std::string& dir, const LidarParams& lidar,
                   const Eigen::Isometry3d& T_body_lidar, const SiteMapSessionConfig& config = {});
  void on_scan(const lio::ScanResult& r, const OdometryState& s,
               const std::vector<Eigen::Vector3d>& scan_world);
  bool relocalized() const { return relocalized_; }
  /// The run's world frame in the site's (identity until relocalized).
  const Eigen::Isometry3d& T_site_world() const { return T_site_world_; }
  /// stats.json fields: relocalized, reloc_attempts, reloc_stamp_s, reloc_ms, the reason of
  /// the last refusal, T_site_world.
  nlohmann::json stats() const;

 private:
  SiteMapSessionConfig config_;
  lio::RelocalizerConfig reloc_config_;
  lio::SiteMap site_;
  lio::KeyframeDatabase db_;
  mapping::VoxelHashMap map_;
  std::unique_ptr<lio::Relocalizer> relocalizer_;
  RecentScans recent_;
  bool relocalized_ = false;
  bool have_start_ = false;
  double start_z_ = 0.0;
  int scans_since_attempt_ = 0;
  int attempts_ = 0;
  double reloc_stamp_s_ = -1.0;
  double reloc_ms_ = 0.0;
  std::string last_reason_;
  Eigen::Isometry3d T_site_world_ = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Vector4d> estimates_;  ///< accepted T_site_world: x, y, z, yaw
  std::size_t site_keyframes_ = 0;
};

/// --load-map outputs: `dir`/trajectory.tum rewritten in the site frame (when relocalized),
/// `dir`/trajectory_odom.tum the run's own frame. Throws earol::Error when a file cannot be
/// written.
void write_site_outputs(const std::string& dir, const SiteMapLocalizer& localizer,
                        const lio::RunRecorder& recorder);

}  // namespace earol::app
