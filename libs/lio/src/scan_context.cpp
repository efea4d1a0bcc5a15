#include "earol/lio/scan_context.hpp"

#include <algorithm>
#include <cmath>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "earol/core/so3.hpp"

namespace earol::lio {

void ScanContextConfig::validate() const {
  EAROL_CHECK(rings >= 1 && rings <= 1000,
              "reloc.scan_context.rings must be in [1, 1000], got " << rings);
  EAROL_CHECK(sectors >= 4 && sectors <= 3600,
              "reloc.scan_context.sectors must be in [4, 3600], got " << sectors);
  EAROL_CHECK(std::isfinite(max_radius_m) && max_radius_m > 0.0,
              "reloc.scan_context.max_radius_m must be positive, got " << max_radius_m);
  EAROL_CHECK(
      std::isfinite(height_offset_m) && height_offset_m >= 0.0,
      "reloc.scan_context.height_offset_m must be finite and >= 0, got " << height_offset_m);
}

ScanContext make_scan_context(const std::vector<Vec3>& points_level,
                              const ScanContextConfig& config) {
  config.validate();
  ScanContext sc;
  sc.matrix = Eigen::MatrixXd::Zero(config.rings, config.sectors);
  const double ring_scale = config.rings / config.max_radius_m;
  const double sector_scale = config.sectors / (2.0 * kPi);
  for (const Vec3& p : points_level) {
    if (!p.allFinite()) continue;
    const double r = std::hypot(p.x(), p.y());
    if (r >= config.max_radius_m || r <= 0.0) continue;
    const int ring = std::min(config.rings - 1, static_cast<int>(r * ring_scale));
    const double azimuth = std::atan2(p.y(), p.x());
    const int sector =
        std::clamp(static_cast<int>((azimuth + kPi) * sector_scale), 0, config.sectors - 1);
    // A point below −height_offset_m still marks its bin as seen (smallest positive value).
    const double h = std::max(p.z() + config.height_offset_m, 1e-3);
    double& bin = sc.matrix(ring, sector);
    bin = std::max(bin, h);
  }
  sc.ring_key = (sc.matrix.array() > 0.0).cast<double>().rowwise().mean();
  return sc;
}

ScanContextMatch scan_context_distance(const ScanContext& query, const ScanContext& candidate) {
  EAROL_CHECK(query.matrix.rows() == candidate.matrix.rows() &&
                  query.matrix.cols() == candidate.matrix.cols(),
              "Scan Contexts of different sizes: "
                  << query.matrix.rows() << "x" << query.matrix.cols() << " vs "
                  << candidate.matrix.rows() << "x" << candidate.matrix.cols());
  const int ns = static_cast<int>(query.matrix.cols());
  const Eigen::RowVectorXd qn = query.matrix.colwise().norm();
  const Eigen::RowVectorXd cn = candidate.matrix.colwise().norm();
  ScanContextMatch best;
  for (int s = 0; s < ns; ++s) {
    // Kim & Kim Eq. (5): mean over the column pairs where both have points of 1 − cos.
    double sum = 0.0;
    int count = 0;
    for (int j = 0; j < ns; ++j) {
      const int k = (j + s) % ns;
      if (qn[j] <= 0.0 || cn[k] <= 0.0) continue;
      sum += 1.0 - query.matrix.col(j).dot(candidate.matrix.col(k)) / (qn[j] * cn[k]);
      ++count;
    }
    if (count == 0) continue;
    const double d = sum / count;
    if (d < best.distance) {
      best.distance = d;
      best.shift = s;
    }
  }
  best.yaw_rad = so3::wrap_angle(best.shift * 2.0 * kPi / ns);
  return best;
}

}  // namespace earol::lio
