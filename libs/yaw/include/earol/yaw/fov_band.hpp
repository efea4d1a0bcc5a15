#pragma once
/// \file
/// The tilted mount's elevation band per body azimuth as elevation-bin
/// bounds of a world-azimuth × elevation histogram, and the sum of a prefix-summed histogram
/// inside that band at a yaw. Shared by MountEntropySource (the occupancy grid's cells) and
/// MountPointSource (supplied points), which differ only in what they put into the histogram.

#include <vector>

#include "earol/yaw/visibility.hpp"

namespace earol::yaw {

inline constexpr int kBandSamples = 360;  ///< body azimuths at which the band is tabulated (1°)

/// The band in histogram bins: for body azimuth −π + m·band_step_rad, elevation bins
/// [lo_bins[m], hi_bins[m]] (hi < lo: the mount sees nothing there).
struct FovBand {
  double band_step_rad = 0.0;
  double elevation_min_rad = 0.0;  ///< lower edge of elevation bin 0 [rad]
  int elevation_bins = 0;
  std::vector<double> lo_bins, hi_bins;
};

/// The band of `visibility` with elevation bins of `elevation_bin_rad`, spanning the band's
/// elevations plus one bin each side (within ±89°). Throws earol::Error naming `who` when the
/// mount sees no elevation at any azimuth.
FovBand make_fov_band(const MountVisibility& visibility, double elevation_bin_rad, const char* who);

/// Σ over the `azimuth_bins` columns of `prefix` (per column elevation_bins + 1 prefix sums)
/// between the band's bounds at each column's body azimuth for the yaw `yaw_rad`, bounds
/// interpolated between the tabulated samples and bins cut linearly.
double sum_in_band(const FovBand& band, const std::vector<double>& prefix, int azimuth_bins,
                   double azimuth_bin_rad, double yaw_rad);

}  // namespace earol::yaw
