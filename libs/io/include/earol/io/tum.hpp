#pragma once
/// \file
/// TUM trajectory files: one pose per line, `t x y z qx qy qz qw` (Hamilton quaternion,
/// Eigen's x, y, z, w order), `#` comments and blank lines allowed. earol writes
/// `T_world_body` of the vehicle body frame (docs/design.md).

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "earol/core/time.hpp"

namespace earol::io {

/// One timestamped pose of a trajectory file.
struct TumPose {
  Seconds stamp_s = 0.0;                                ///< [s]
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();  ///< T_world_body
};

/// Read a TUM file. Throws earol::Error naming the file and line for a missing file, a
/// malformed line (not 8 finite numbers), a quaternion whose norm is not 1 within 1e-3
/// (accepted ones are renormalised), and time going backwards or repeating.
std::vector<TumPose> read_tum(const std::string& path);

/// Parse TUM text; `origin` names the source in error messages.
std::vector<TumPose> parse_tum(const std::string& text, const std::string& origin);

/// Write a TUM file with full double precision (round-trips exactly); the same poses give
/// the same bytes. Throws earol::Error when the file cannot be written or a pose is not finite.
void write_tum(const std::string& path, const std::vector<TumPose>& poses);

/// The text write_tum() writes.
std::string format_tum(const std::vector<TumPose>& poses);

}  // namespace earol::io
