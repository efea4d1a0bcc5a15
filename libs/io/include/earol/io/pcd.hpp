#pragma once
/// \file
/// PCD point clouds (x y z float), read and written with PCL's io inside io's sources, so
/// the files load in PCL and CloudCompare. No PCL type appears here.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace earol::io {

/// Write points as a PCL `PointXYZ` cloud (binary by default, ASCII otherwise). Throws
/// earol::Error when the file cannot be written or a point is not finite.
void write_pcd(const std::string& path, const std::vector<Eigen::Vector3f>& points_world,
               bool binary = true);

/// Read the x, y, z fields of any PCD file PCL reads (ASCII, binary, binary_compressed);
/// non-finite points are dropped. Throws earol::Error for a missing, truncated or malformed
/// file and for one without finite points.
std::vector<Eigen::Vector3f> read_pcd_points(const std::string& path);

}  // namespace earol::io
