// TUM trajectory files (see tum.hpp).
#include "earol/io/tum.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "earol/core/error.hpp"

namespace earol::io {

namespace {
constexpr double kQuaternionNormTolerance = 1e-3;
}  // namespace

std::vector<TumPose> parse_tum(const std::string& text, const std::string& origin) {
  std::vector<TumPose> poses;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    // strtod instead of streams: it reads "nan"/"inf" so that they can be rejected by name, and
    // round-trips the 17 significant digits write_tum() emits.
    double v[8];
    const char* p = line.c_str();
    int count = 0;
    for (; count < 8; ++count) {
      char* end = nullptr;
      errno = 0;
      v[count] = std::strtod(p, &end);
      if (end == p) break;
      p = end;
    }
    while (*p == ' ' || *p == '\t' || *p == ',') ++p;
    EAROL_CHECK(count == 8 && *p == '\0',
                origin << ":" << line_no << ": expected 8 numbers 't x y z qx qy qz qw', got '"
                       << line << "'");
    for (int i = 0; i < 8; ++i) {
      EAROL_CHECK(std::isfinite(v[i]), origin << ":" << line_no << ": value " << i + 1
                                              << " is not finite in '" << line << "'");
    }
    Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    EAROL_CHECK(std::abs(q.norm() - 1.0) < kQuaternionNormTolerance,
                origin << ":" << line_no << ": quaternion norm " << q.norm()
                       << " is not 1 (qx qy qz qw = " << v[4] << " " << v[5] << " " << v[6] << " "
                       << v[7] << ")");
    if (!poses.empty()) {
      EAROL_CHECK(
          v[0] > poses.back().stamp_s,
          origin << ":" << line_no << ": time " << v[0]
                 << (v[0] == poses.back().stamp_s ? " repeats" : " goes backwards from ")
                 << (v[0] == poses.back().stamp_s ? "" : std::to_string(poses.back().stamp_s))
                 << " (stamps must increase)");
    }
    q.normalize();
    TumPose pose;
    pose.stamp_s = v[0];
    pose.T.setIdentity();
    pose.T.linear() = q.toRotationMatrix();
    pose.T.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    poses.push_back(pose);
  }
  return poses;
}

std::vector<TumPose> read_tum(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  EAROL_CHECK(in, "cannot open TUM file '" << path << "'");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_tum(text.str(), path);
}

std::string format_tum(const std::vector<TumPose>& poses) {
  std::string out;
  out.reserve(poses.size() * 200);
  char buf[512];
  for (const TumPose& pose : poses) {
    const Eigen::Vector3d& p = pose.T.translation();
    Eigen::Quaterniond q(pose.T.rotation());
    q.normalize();
    // One sign per rotation so that equal poses give equal bytes.
    if (q.w() < 0.0) q.coeffs() = -q.coeffs();
    EAROL_CHECK(std::isfinite(pose.stamp_s) && p.allFinite() && q.coeffs().allFinite(),
                "TUM pose at " << pose.stamp_s << " s is not finite");
    // %.17g round-trips every double.
    std::snprintf(buf, sizeof(buf), "%.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n",
                  pose.stamp_s, p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w());
    out += buf;
  }
  return out;
}

void write_tum(const std::string& path, const std::vector<TumPose>& poses) {
  const std::string text = format_tum(poses);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  EAROL_CHECK(out, "cannot write TUM file '" << path << "'");
  out << text;
  out.flush();
  EAROL_CHECK(out, "writing TUM file '" << path << "' failed");
}

}  // namespace earol::io
