#pragma once
/// \file
/// The keyframes of a mapped site with their place descriptors, and nearest-neighbour search
/// over them (issue 21). Exact search: a keyframe every metre of a flight is a few hundred
/// to a few thousand entries, where a linear scan over 72-value descriptors takes
/// microseconds and needs no index to keep up to date.

#include <Eigen/Geometry>
#include <vector>

#include "earol/lio/place_descriptor.hpp"
#include "earol/lio/scan_context.hpp"

namespace earol::lio {

/// A keyframe: where the body was and what its local cloud looked like.
struct Keyframe {
  Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
  /// Rotation of the levelled frame (z up, same yaw as the body) into the body frame's
  /// orientation: p_level = R_level_body · p_body. From the gravity estimate.
  Mat3 R_level_body = Mat3::Identity();
  SphericalHarmonicDescriptor sh;
  ScanContext scan_context;
};

/// One search result.
struct KeyframeCandidate {
  int index = -1;         ///< into KeyframeDatabase
  double distance = 0.0;  ///< descriptor distance
  double yaw_rad = 0.0;   ///< Scan Context only: yaw of the query's levelled frame in the
                          ///< keyframe's (see ScanContextMatch)
};

class KeyframeDatabase {
 public:
  /// Appends a keyframe; throws earol::Error when its descriptors do not have the size of
  /// the first keyframe's.
  void add(Keyframe keyframe);
  std::size_t size() const { return keyframes_.size(); }
  bool empty() const { return keyframes_.empty(); }
  const Keyframe& operator[](std::size_t i) const { return keyframes_[i]; }
  const std::vector<Keyframe>& keyframes() const { return keyframes_; }

  /// The k keyframes nearest to `query` in descriptor_distance, nearest first (exact).
  std::vector<KeyframeCandidate> nearest_spherical_harmonic(
      const SphericalHarmonicDescriptor& query, int k) const;
  /// Scan Context's two-stage search: the `ring_key_candidates` nearest ring keys (L2), then
  /// the k of them nearest in the column-shift distance, nearest first, with their yaw.
  /// ring_key_candidates ≤ 0 compares the full distance against every keyframe.
  std::vector<KeyframeCandidate> nearest_scan_context(const ScanContext& query, int k,
                                                      int ring_key_candidates = 10) const;

 private:
  std::vector<Keyframe> keyframes_;
};

}  // namespace earol::lio
