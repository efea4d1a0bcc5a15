#include "earol/yaw/fov_band.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "earol/core/error.hpp"
#include "earol/yaw/angles.hpp"

namespace earol::yaw {
namespace {
constexpr double kEmptyBand = 1e9;
}  // namespace

FovBand make_fov_band(const MountVisibility& visibility, double elevation_bin_rad, const char* who) {
  FovBand band;
  band.band_step_rad = 2.0 * kPi / kBandSamples;
  std::vector<double> lo(kBandSamples), hi(kBandSamples);
  std::vector<bool> seen(kBandSamples);
  double el_lo = kPi, el_hi = -kPi;
  for (int m = 0; m < kBandSamples; ++m) {
    double a = 0.0, b = 0.0;
    seen[m] = visibility.body_elevation_band(-kPi + m * band.band_step_rad, a, b);
    lo[m] = a;
    hi[m] = b;
    if (seen[m]) {
      el_lo = std::min(el_lo, a);
      el_hi = std::max(el_hi, b);
    }
  }
  EAROL_CHECK(el_lo < el_hi, who << ": the mount sees no elevation at any azimuth");
  band.elevation_min_rad = std::max(el_lo - elevation_bin_rad, deg_to_rad(-89.0));
  const double el_max = std::min(el_hi + elevation_bin_rad, deg_to_rad(89.0));
  band.elevation_bins = std::max(
      1, static_cast<int>(std::ceil((el_max - band.elevation_min_rad) / elevation_bin_rad)));
  band.lo_bins.resize(kBandSamples);
  band.hi_bins.resize(kBandSamples);
  for (int m = 0; m < kBandSamples; ++m) {
    band.lo_bins[m] = seen[m] ? (lo[m] - band.elevation_min_rad) / elevation_bin_rad : kEmptyBand;
    band.hi_bins[m] = seen[m] ? (hi[m] - band.elevation_min_rad) / elevation_bin_rad : -kEmptyBand;
  }
  return band;
}

double sum_in_band(const FovBand& band, const std::vector<double>& prefix, int azimuth_bins,
                   double azimuth_bin_rad, double yaw_rad) {
  const int E = band.elevation_bins;
  // Integral of azimuth bin a's elevation column from its bottom up to u bins (linear share of
  // the bin cut).
  auto integral = [&](int a, double u) {
    if (u <= 0.0) return 0.0;
    const double* pre = prefix.data() + static_cast<std::size_t>(a) * (E + 1);
    if (u >= E) return pre[E];
    const int b = static_cast<int>(u);
    return pre[b] + (u - b) * (pre[b + 1] - pre[b]);
  };
  const std::vector<double>& lo = band.lo_bins;
  const std::vector<double>& hi = band.hi_bins;
  // Bin a's body azimuth −π + (a + ½)·w − ψ in band samples, stepped without a wrap per bin.
  const double step = azimuth_bin_rad / band.band_step_rad;
  double x = (0.5 * azimuth_bin_rad - yaw_rad) / band.band_step_rad;
  x -= kBandSamples * std::floor(x / kBandSamples);
  double sum = 0.0;
  for (int a = 0; a < azimuth_bins; ++a, x += step) {
    if (x >= kBandSamples) x -= kBandSamples;
    // The band at this bin's body azimuth, interpolated between the tabulated samples.
    int m0 = static_cast<int>(x);
    if (m0 >= kBandSamples) m0 = kBandSamples - 1;
    const double f = x - m0;
    const int m1 = m0 + 1 == kBandSamples ? 0 : m0 + 1;
    double u_lo, u_hi;
    if (hi[m0] < lo[m0] || hi[m1] < lo[m1]) {
      const int m = f < 0.5 ? m0 : m1;  // next to an azimuth that sees nothing: nearest sample
      u_lo = lo[m];
      u_hi = hi[m];
    } else {
      u_lo = lo[m0] + f * (lo[m1] - lo[m0]);
      u_hi = hi[m0] + f * (hi[m1] - hi[m0]);
    }
    if (u_hi > u_lo) sum += integral(a, u_hi) - integral(a, u_lo);
  }
  return sum;
}

}  // namespace earol::yaw
