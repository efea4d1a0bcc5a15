#pragma once
/// \file
/// Scan Context (Kim & Kim, "Scan Context: Egocentric Spatial Descriptor for Place
/// Recognition within 3D Point Cloud Map", IROS 2018), the place descriptor the field compares
/// against; earol uses it beside the spherical-harmonic descriptor and for the yaw of a
/// candidate.
///
/// The levelled cloud (z up, origin at the sensor) is binned in polar coordinates into
/// rings (range) × sectors (azimuth); each bin keeps the largest height of its points (plus
/// `height_offset_m`, so that a bin with points is > 0 and an empty one is 0). The ring key
/// (per ring: the fraction of occupied sectors) is invariant to yaw and preselects
/// candidates; the distance of two contexts is the smallest, over column shifts, of the mean
/// cosine distance between corresponding non-empty columns (the paper's Eq. (5)–(6)), and the
/// minimising shift is the yaw between them.

#include <Eigen/Core>
#include <vector>

#include "earol/lio/nav_state.hpp"

namespace earol::lio {

/// Parameters of Scan Context.
struct ScanContextConfig {
  int rings = 20;                ///< N_r (paper: 20)
  int sectors = 60;              ///< N_s (paper: 60, 6° each)
  double max_radius_m = 20.0;    ///< L_max: points farther away are not used [m]
  double height_offset_m = 2.0;  ///< added to z before the max (values of bins with points > 0) [m]

  /// Throws earol::Error naming the offending field.
  void validate() const;
};

/// One Scan Context: `matrix` is rings × sectors, sector j covering azimuths
/// [−π + j·2π/N_s, −π + (j+1)·2π/N_s).
struct ScanContext {
  Eigen::MatrixXd matrix;
  Eigen::VectorXd ring_key;  ///< per ring: fraction of sectors with points (yaw-invariant)
};

/// Scan Context of `points_level` (levelled frame: z up, origin at the sensor). Non-finite
/// points are skipped.
ScanContext make_scan_context(const std::vector<Vec3>& points_level,
                              const ScanContextConfig& config);

/// Result of comparing two contexts.
struct ScanContextMatch {
  double distance = 1.0;  ///< in [0, 1] (1 when no column pair is comparable)
  int shift = 0;          ///< column shift s: query column j matches candidate column j + s
  /// Yaw of the query frame in the candidate's levelled frame, s·2π/N_s wrapped to (−π, π]:
  /// a point at azimuth α in the query is at α + yaw in the candidate.
  double yaw_rad = 0.0;
};

/// The column-shift distance of `query` to `candidate` (same config), searching every shift.
/// Throws earol::Error when the sizes differ.
ScanContextMatch scan_context_distance(const ScanContext& query, const ScanContext& candidate);

}  // namespace earol::lio
