#include "earol/lio/keyframe_db.hpp"

#include <algorithm>

#include "earol/core/error.hpp"

namespace earol::lio {

namespace {

// The k smallest of `all` by distance, nearest first (ties by index, so results are stable).
std::vector<KeyframeCandidate> k_smallest(std::vector<KeyframeCandidate> all, int k) {
  const auto less = [](const KeyframeCandidate& a, const KeyframeCandidate& b) {
    return a.distance < b.distance || (a.distance == b.distance && a.index < b.index);
  };
  const std::size_t n = std::min<std::size_t>(all.size(), static_cast<std::size_t>(std::max(k, 0)));
  std::partial_sort(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(n), all.end(), less);
  all.resize(n);
  return all;
}

}  // namespace

void KeyframeDatabase::add(Keyframe keyframe) {
  if (!keyframes_.empty()) {
    const Keyframe& first = keyframes_.front();
    EAROL_CHECK(keyframe.sh.energies.size() == first.sh.energies.size(),
                "keyframe " << keyframes_.size() << ": spherical-harmonic descriptor of size "
                            << keyframe.sh.energies.size() << ", the database holds "
                            << first.sh.energies.size());
    EAROL_CHECK(keyframe.scan_context.matrix.rows() == first.scan_context.matrix.rows() &&
                    keyframe.scan_context.matrix.cols() == first.scan_context.matrix.cols(),
                "keyframe " << keyframes_.size() << ": Scan Context of another size");
  }
  EAROL_CHECK(keyframe.T_world_body.matrix().allFinite(),
              "keyframe " << keyframes_.size() << ": non-finite pose");
  keyframes_.push_back(std::move(keyframe));
}

std::vector<KeyframeCandidate> KeyframeDatabase::nearest_spherical_harmonic(
    const SphericalHarmonicDescriptor& query, int k) const {
  std::vector<KeyframeCandidate> all(keyframes_.size());
  for (std::size_t i = 0; i < keyframes_.size(); ++i) {
    all[i].index = static_cast<int>(i);
    all[i].distance = descriptor_distance(query, keyframes_[i].sh);
  }
  return k_smallest(std::move(all), k);
}

std::vector<KeyframeCandidate> KeyframeDatabase::nearest_scan_context(
    const ScanContext& query, int k, int ring_key_candidates) const {
  std::vector<KeyframeCandidate> pre(keyframes_.size());
  for (std::size_t i = 0; i < keyframes_.size(); ++i) {
    pre[i].index = static_cast<int>(i);
    const Eigen::VectorXd& key = keyframes_[i].scan_context.ring_key;
    EAROL_CHECK(key.size() == query.ring_key.size(),
                "Scan Context ring keys of different sizes: " << query.ring_key.size() << " vs "
                                                              << key.size());
    pre[i].distance = (key - query.ring_key).norm();
  }
  if (ring_key_candidates > 0) pre = k_smallest(std::move(pre), ring_key_candidates);
  for (KeyframeCandidate& c : pre) {
    const ScanContextMatch m = scan_context_distance(query, keyframes_[c.index].scan_context);
    c.distance = m.distance;
    c.yaw_rad = m.yaw_rad;
  }
  return k_smallest(std::move(pre), k);
}

}  // namespace earol::lio
