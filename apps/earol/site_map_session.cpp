#include "site_map_session.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "earol/core/so3.hpp"
#include "earol/io/tum.hpp"
#include "earol/yaw/visibility.hpp"
#include "lio_run.hpp"

namespace earol::app {

void SiteMapSessionConfig::validate() const {
  EAROL_CHECK(std::isfinite(keyframe_m) && keyframe_m > 0.0,
              "site map: keyframe_m must be positive, got " << keyframe_m);
  EAROL_CHECK(std::isfinite(keyframe_deg) && keyframe_deg > 0.0,
              "site map: keyframe_deg must be positive, got " << keyframe_deg);
  EAROL_CHECK(scans_per_cloud >= 1,
              "site map: scans_per_cloud must be >= 1, got " << scans_per_cloud);
  EAROL_CHECK(reloc_every_scans >= 1,
              "site map: reloc_every_scans must be >= 1, got " << reloc_every_scans);
  EAROL_CHECK(std::isfinite(min_height_m), "site map: min_height_m must be finite");
  EAROL_CHECK(relocalizations >= 1,
              "site map: relocalizations must be >= 1, got " << relocalizations);
  EAROL_CHECK(virtual_headings >= 0,
              "site map: virtual_headings must be >= 0, got " << virtual_headings);
}

lio::RelocalizerConfig site_relocalizer_config(const Eigen::Isometry3d& T_body_lidar) {
  lio::RelocalizerConfig c;
  c.lidar_origin_body = T_body_lidar.translation();
  return c;
}

void RecentScans::push(const std::vector<Eigen::Vector3d>& scan_world) {
  recent_.push_back(scan_world);
  while (static_cast<int>(recent_.size()) > scans_) recent_.pop_front();
}

std::vector<Eigen::Vector3d> RecentScans::cloud_body(const Eigen::Isometry3d& T_world_body) const {
  const Eigen::Isometry3d T_body_world = T_world_body.inverse();
  std::vector<Eigen::Vector3d> out;
  for (const auto& scan : recent_) {
    for (const Eigen::Vector3d& p : scan) out.push_back(T_body_world * p);
  }
  return out;
}

namespace {

bool updated(const lio::ScanResult& r) {
  return r.status == lio::ScanResult::Status::kUpdated ||
         r.status == lio::ScanResult::Status::kMapInitialised;
}

}  // namespace

SiteMapRecorder::SiteMapRecorder(const lio::RelocalizerConfig& reloc,
                                 const SiteMapSessionConfig& config)
    : reloc_(reloc), config_(config), recent_(config.scans_per_cloud) {
  reloc_.validate();
  config_.validate();
  site_.sh = reloc_.sh;
  site_.scan_context = reloc_.scan_context;
}

void SiteMapRecorder::on_scan(const lio::ScanResult& r, const OdometryState& s,
                              const std::vector<Eigen::Vector3d>& scan_world) {
  if (!updated(r) || !s.T_world_body.matrix().allFinite()) return;
  recent_.push(scan_world);
  if (!recent_.full()) return;
  const Eigen::Isometry3d& T = s.T_world_body;
  if (have_last_) {
    const double moved = (T.translation() - last_.translation()).norm();
    const double turned = rad_to_deg(so3::log(last_.linear().transpose() * T.linear()).norm());
    if (moved < config_.keyframe_m && turned < config_.keyframe_deg) return;
  }
  const std::vector<Eigen::Vector3d> cloud_body = recent_.cloud_body(T);
  site_.keyframes.add(lio::make_keyframe(cloud_body, T, reloc_));
  const Eigen::Vector3d origin_world = T * reloc_.lidar_origin_body;
  for (const Eigen::Vector3d& p : cloud_body) {
    if (p.norm() < reloc_.min_range_m) continue;
    site_.points_world.push_back(T * p);
    site_.views_world.push_back((origin_world - site_.points_world.back()).normalized());
  }
  const int n = static_cast<int>(site_.keyframes.size());
  if (n >= 2) {
    lio::PoseGraphEdge e;
    e.from = n - 2;
    e.to = n - 1;
    e.T_from_to = last_.inverse() * T;
    // Odometry drifts about 1 % of the distance: σ of 2 cm and 0.2° per keyframe step.
    e.information.diagonal() << Eigen::Vector3d::Constant(1.0 / (0.02 * 0.02)),
        Eigen::Vector3d::Constant(1.0 / std::pow(deg_to_rad(0.2), 2));
    site_.edges.push_back(e);
  }
  last_ = T;
  have_last_ = true;
}

void SiteMapRecorder::save(const std::string& dir) const {
  EAROL_CHECK(site_.keyframes.size() >= 2, "--save-map: the run made "
                                               << site_.keyframes.size()
                                               << " keyframes (needs >= 2: fly at least "
                                               << config_.keyframe_m << " m)");
  lio::save_site_map(dir, site_);
}

SiteMapLocalizer::SiteMapLocalizer(const std::string& dir, const LidarParams& lidar,
                                   const Eigen::Isometry3d& T_body_lidar,
                                   const SiteMapSessionConfig& config)
    : config_(config),
      reloc_config_(site_relocalizer_config(T_body_lidar)),
      site_(lio::load_site_map(dir)),
      map_([] {
        mapping::VoxelMapConfig c;
        c.view_directions = true;  // the two faces of a thin wall stay apart
        return c;
      }()),
      recent_(config.scans_per_cloud) {
  config_.validate();
  EAROL_CHECK(site_.sh.max_degree == reloc_config_.sh.max_degree &&
                  site_.sh.shell_edges_m == reloc_config_.sh.shell_edges_m &&
                  site_.scan_context.rings == reloc_config_.scan_context.rings &&
                  site_.scan_context.sectors == reloc_config_.scan_context.sectors &&
                  site_.scan_context.max_radius_m == reloc_config_.scan_context.max_radius_m &&
                  site_.scan_context.height_offset_m == reloc_config_.scan_context.height_offset_m,
              "--load-map " << dir
                            << ": the map's descriptors were made with other parameters than "
                               "this build's");
  EAROL_CHECK(site_.keyframes.size() >= 1, "--load-map " << dir << ": the map has no keyframes");
  site_keyframes_ = site_.keyframes.size();
  if (site_.views_world.empty()) {
    map_.insert(site_.points_world);
  } else {
    map_.insert(site_.points_world, site_.views_world);
  }
  std::vector<Eigen::Vector3d> positions;
  for (const lio::Keyframe& kf : site_.keyframes.keyframes()) {
    db_.add(kf);
    const Eigen::Vector3d p = kf.T_world_body.translation();
    bool near = false;
    for (const Eigen::Vector3d& q : positions) near = near || (q - p).norm() < 0.5;
    if (!near) positions.push_back(p);
  }
  lio::VirtualViewConfig vc;
  vc.headings = config_.virtual_headings;
  vc.sensor_height_m = reloc_config_.lidar_origin_body.z();
  const lio::FieldOfView fov = [visibility = yaw::MountVisibility(lidar)](
                                   const Eigen::Vector3d& p_rel, double yaw_rad) {
    return visibility.is_visible(p_rel, yaw_rad);
  };
  for (lio::Keyframe& kf :
       lio::render_virtual_keyframes(map_.points(), positions, fov, vc, reloc_config_)) {
    db_.add(std::move(kf));
  }
  relocalizer_ = std::make_unique<lio::Relocalizer>(reloc_config_, db_, map_, fov);
}

void SiteMapLocalizer::on_scan(const lio::ScanResult& r, const OdometryState& s,
                               const std::vector<Eigen::Vector3d>& scan_world) {
  if (static_cast<int>(estimates_.size()) >= config_.relocalizations || !updated(r) ||
      !s.T_world_body.matrix().allFinite())
    return;
  recent_.push(scan_world);
  const Eigen::Isometry3d& T = s.T_world_body;
  if (!have_start_) {
    start_z_ = T.translation().z();
    have_start_ = true;
  }
  // In flight (the view of a vehicle on the ground is not what the keyframes saw), with a
  // full cloud, every reloc_every_scans scans.
  if (T.translation().z() - start_z_ < config_.min_height_m || !recent_.full()) return;
  if (++scans_since_attempt_ < config_.reloc_every_scans && attempts_ > 0) return;
  scans_since_attempt_ = 0;
  ++attempts_;
  const auto t0 = std::chrono::steady_clock::now();
  const Eigen::Vector3d g_body = T.linear().transpose() * Eigen::Vector3d(0.0, 0.0, -1.0);
  const lio::RelocalizationResult res = relocalizer_->relocalize(recent_.cloud_body(T), g_body);
  reloc_ms_ +=
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (!res.accepted()) {
    last_reason_ = res.status == lio::RelocalizationResult::Status::kRejected
                       ? lio::to_string(res.reason)
                       : "no_candidates";
    return;
  }
  if (!relocalized_) reloc_stamp_s_ = r.stamp_s;
  relocalized_ = true;
  // Both frames are levelled by gravity: the transform between them is a yaw and a shift (the
  // registration's tilt against the odometry's, up to max_tilt_deg, would tilt the whole run).
  const Eigen::Isometry3d T_full = res.T_world_body * T.inverse();
  const double yaw = std::atan2(T_full.linear()(1, 0), T_full.linear()(0, 0));
  Eigen::Vector4d e;
  e << res.T_world_body.translation() - so3::rot_z(yaw) * T.translation(), yaw;
  estimates_.push_back(e);
  // The median of the accepted estimates, per component (yaws unwrapped around the first).
  std::vector<double> c[4];
  for (const Eigen::Vector4d& x : estimates_) {
    for (int k = 0; k < 3; ++k) c[k].push_back(x[k]);
    c[3].push_back(estimates_.front()[3] + so3::wrap_angle(x[3] - estimates_.front()[3]));
  }
  const auto median_of = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  T_site_world_.linear() = so3::rot_z(median_of(c[3]));
  T_site_world_.translation() = Eigen::Vector3d(median_of(c[0]), median_of(c[1]), median_of(c[2]));
}

nlohmann::json SiteMapLocalizer::stats() const {
  nlohmann::json j;
  j["relocalized"] = relocalized_;
  j["reloc_attempts"] = attempts_;
  j["reloc_stamp_s"] = reloc_stamp_s_;
  j["reloc_accepted"] = estimates_.size();
  nlohmann::json est = nlohmann::json::array();
  for (const Eigen::Vector4d& e : estimates_) est.push_back({e[0], e[1], e[2], rad_to_deg(e[3])});
  j["reloc_estimates_xyz_yaw_deg"] = est;
  j["reloc_ms_total"] = reloc_ms_;
  j["reloc_last_refusal"] = last_reason_;
  j["site_keyframes"] = site_keyframes_;
  j["site_rendered_views"] = db_.size() - site_keyframes_;
  const Eigen::Vector3d t = T_site_world_.translation();
  const Eigen::Quaterniond q(T_site_world_.linear());
  j["T_site_world"] = {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()};
  return j;
}

void write_site_outputs(const std::string& dir, const SiteMapLocalizer& localizer,
                        const lio::RunRecorder& recorder) {
  const std::vector<io::TumPose> own = tum_poses(recorder);
  io::write_tum(dir + "/trajectory_odom.tum", own);
  if (!localizer.relocalized()) return;
  std::vector<io::TumPose> site;
  site.reserve(own.size());
  for (const io::TumPose& p : own) site.push_back({p.stamp_s, localizer.T_site_world() * p.T});
  io::write_tum(dir + "/trajectory.tum", site);
}

}  // namespace earol::app
