#include "earol/lio/virtual_views.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "earol/core/so3.hpp"

namespace earol::lio {

void VirtualViewConfig::validate() const {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  EAROL_CHECK(headings >= 0 && headings <= 360,
              "virtual_views.headings must be in [0, 360], got " << headings);
  EAROL_CHECK(positive(max_range_m),
              "virtual_views.max_range_m must be positive, got " << max_range_m);
  EAROL_CHECK(positive(bin_deg) && bin_deg <= 10.0,
              "virtual_views.bin_deg must be in (0, 10], got " << bin_deg);
  EAROL_CHECK(std::isfinite(point_spacing_m) && point_spacing_m >= 0.0,
              "virtual_views.point_spacing_m must be >= 0, got " << point_spacing_m);
  EAROL_CHECK(std::isfinite(occlusion_margin_m) && occlusion_margin_m >= 0.0,
              "virtual_views.occlusion_margin_m must be >= 0, got " << occlusion_margin_m);
  EAROL_CHECK(max_splat_bins >= 0 && max_splat_bins <= 50,
              "virtual_views.max_splat_bins must be in [0, 50], got " << max_splat_bins);
  EAROL_CHECK(std::isfinite(sensor_height_m),
              "virtual_views.sensor_height_m must be finite, got " << sensor_height_m);
}

std::vector<Vec3> render_visible_points(const std::vector<Vec3>& map_points_world,
                                        const Vec3& p_world_sensor, const VirtualViewConfig& c) {
  c.validate();
  EAROL_CHECK(p_world_sensor.allFinite(), "render_visible_points: non-finite sensor position");
  const double bin = deg_to_rad(c.bin_deg);
  const int n_az = static_cast<int>(std::ceil(2.0 * kPi / bin));
  const int n_el = static_cast<int>(std::ceil(kPi / bin)) + 1;
  const double max_r2 = c.max_range_m * c.max_range_m;

  // The points in range with their bin and range.
  struct Polar {
    int az, el;
    float r;
    std::size_t i;
  };
  std::vector<Polar> polar;
  for (std::size_t i = 0; i < map_points_world.size(); ++i) {
    const Vec3 d = map_points_world[i] - p_world_sensor;
    const double r2 = d.squaredNorm();
    if (!(r2 <= max_r2) || r2 < 1e-6) continue;
    const double r = std::sqrt(r2);
    const double az = std::atan2(d.y(), d.x());  // [−π, π]
    const double el = std::asin(std::clamp(d.z() / r, -1.0, 1.0));
    const int ia = std::min(n_az - 1, static_cast<int>((az + kPi) / bin));
    const int ie = std::clamp(static_cast<int>((el + 0.5 * kPi) / bin), 0, n_el - 1);
    polar.push_back({ia, ie, static_cast<float>(r), i});
  }

  // Splatted depth: each point covers the bins within its patch's angular half-width.
  std::vector<float> depth(static_cast<std::size_t>(n_az) * n_el,
                           std::numeric_limits<float>::infinity());
  for (const Polar& q : polar) {
    const double half = 0.5 * c.point_spacing_m / q.r;
    const int ke = std::min(c.max_splat_bins, static_cast<int>(half / bin));
    const double el_center = (q.el + 0.5) * bin - 0.5 * kPi;
    const double cos_el = std::max(std::cos(el_center), 1e-3);
    const int ka = std::min({c.max_splat_bins, static_cast<int>(half / (bin * cos_el)), n_az / 2});
    for (int de = -ke; de <= ke; ++de) {
      const int e = q.el + de;
      if (e < 0 || e >= n_el) continue;
      for (int da = -ka; da <= ka; ++da) {
        const int a = ((q.az + da) % n_az + n_az) % n_az;
        float& d = depth[static_cast<std::size_t>(e) * n_az + a];
        d = std::min(d, q.r);
      }
    }
  }

  // The nearest point of every bin, when not behind the splatted depth.
  std::vector<std::size_t> nearest(depth.size(), std::numeric_limits<std::size_t>::max());
  std::vector<float> nearest_r(depth.size(), std::numeric_limits<float>::infinity());
  for (const Polar& q : polar) {
    const std::size_t b = static_cast<std::size_t>(q.el) * n_az + q.az;
    if (q.r > depth[b] + c.occlusion_margin_m || q.r >= nearest_r[b]) continue;
    nearest_r[b] = q.r;
    nearest[b] = q.i;
  }
  std::vector<Vec3> out;
  for (const std::size_t i : nearest) {
    if (i != std::numeric_limits<std::size_t>::max()) out.push_back(map_points_world[i]);
  }
  return out;
}

std::vector<Keyframe> render_virtual_keyframes(const std::vector<Vec3>& map_points_world,
                                               const std::vector<Vec3>& positions_world,
                                               const FieldOfView& fov,
                                               const VirtualViewConfig& config,
                                               const RelocalizerConfig& reloc_config) {
  config.validate();
  reloc_config.validate();
  EAROL_CHECK(static_cast<bool>(fov), "render_virtual_keyframes: no field of view given");
  std::vector<Keyframe> out;
  if (config.headings == 0) return out;
  out.reserve(positions_world.size() * static_cast<std::size_t>(config.headings));
  std::vector<Vec3> body;
  for (const Vec3& p : positions_world) {
    EAROL_CHECK(p.allFinite(), "render_virtual_keyframes: non-finite position");
    const std::vector<Vec3> seen =
        render_visible_points(map_points_world, p + Vec3(0.0, 0.0, config.sensor_height_m), config);
    for (int k = 0; k < config.headings; ++k) {
      const double yaw = -kPi + 2.0 * kPi * k / config.headings;
      Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
      T_world_body.linear() = so3::rot_z(yaw);
      T_world_body.translation() = p;
      const Mat3 R_body_world = T_world_body.linear().transpose();
      body.clear();
      for (const Vec3& q : seen) {
        const Vec3 rel = q - p;
        if (fov(rel, yaw)) body.push_back(R_body_world * rel);
      }
      out.push_back(make_keyframe(body, T_world_body, reloc_config));
    }
  }
  return out;
}

}  // namespace earol::lio
