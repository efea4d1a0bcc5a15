#include "earol/lio/place_descriptor.hpp"

#include <array>
#include <cmath>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"

namespace earol::lio {

namespace {
constexpr int kMaxDegree = 32;
}  // namespace

void SphericalHarmonicConfig::validate() const {
  EAROL_CHECK(max_degree >= 1 && max_degree <= kMaxDegree,
              "reloc.sh.max_degree must be in [1, " << kMaxDegree << "], got " << max_degree);
  EAROL_CHECK(shell_edges_m.size() >= 2,
              "reloc.sh.shell_edges_m needs at least 2 edges, got " << shell_edges_m.size());
  for (std::size_t k = 0; k < shell_edges_m.size(); ++k) {
    EAROL_CHECK(
        std::isfinite(shell_edges_m[k]) && shell_edges_m[k] >= 0.0,
        "reloc.sh.shell_edges_m[" << k << "] must be finite and >= 0, got " << shell_edges_m[k]);
    EAROL_CHECK(k == 0 || shell_edges_m[k] > shell_edges_m[k - 1],
                "reloc.sh.shell_edges_m must increase, [" << k << "] = " << shell_edges_m[k]
                                                          << " after " << shell_edges_m[k - 1]);
  }
}

void real_spherical_harmonics(int max_degree, const Vec3& u, double* out) {
  EAROL_ASSERT(max_degree >= 0 && max_degree <= kMaxDegree);
  const double x = u.x(), y = u.y(), z = u.z();
  // Q_l^m = N̄ P_l^m(z) / sin^m θ: a polynomial in z (the normalised associated Legendre
  // function without its sin^m θ factor), by the standard stable recurrences:
  //   Q_m^m     = √((2m+1)/(2m)) Q_{m−1}^{m−1},   Q_0^0 = 1/√(4π)
  //   Q_{m+1}^m = √(2m+3) z Q_m^m
  //   Q_l^m     = a_lm (z Q_{l−1}^m − b_lm Q_{l−2}^m),
  //   a_lm = √((4l²−1)/(l²−m²)),  b_lm = √(((l−1)²−m²)/(4(l−1)²−1)).
  // sin^m θ (cos mφ, sin mφ) = (Re, Im) of (x + iy)^m.
  double q_mm = 1.0 / std::sqrt(4.0 * kPi);
  double c_m = 1.0, s_m = 0.0;  // Re, Im of (x + iy)^m
  for (int m = 0; m <= max_degree; ++m) {
    if (m > 0) {
      q_mm *= std::sqrt((2.0 * m + 1.0) / (2.0 * m));
      const double c = x * c_m - y * s_m;
      s_m = x * s_m + y * c_m;
      c_m = c;
    }
    const double cos_part = m == 0 ? 1.0 : std::sqrt(2.0) * c_m;
    const double sin_part = std::sqrt(2.0) * s_m;
    double q_prev2 = 0.0, q_prev = q_mm;
    for (int l = m; l <= max_degree; ++l) {
      double q;
      if (l == m) {
        q = q_mm;
      } else if (l == m + 1) {
        q = std::sqrt(2.0 * m + 3.0) * z * q_mm;
      } else {
        const double ll = l, mm = m;
        const double a = std::sqrt((4.0 * ll * ll - 1.0) / (ll * ll - mm * mm));
        const double b =
            std::sqrt(((ll - 1.0) * (ll - 1.0) - mm * mm) / (4.0 * (ll - 1.0) * (ll - 1.0) - 1.0));
        q = a * (z * q_prev - b * q_prev2);
      }
      if (l > m) {
        q_prev2 = q_prev;
        q_prev = q;
      }
      out[sh_index(l, m)] = q * cos_part;
      if (m > 0) out[sh_index(l, -m)] = q * sin_part;
    }
  }
}

SphericalHarmonicDescriptor spherical_harmonic_descriptor(const std::vector<Vec3>& points,
                                                          const SphericalHarmonicConfig& config) {
  config.validate();
  const int L = config.max_degree;
  const int shells = config.num_shells();
  const int per_shell = (L + 1) * (L + 1);
  // Coefficients a_lm per shell, accumulated point by point.
  Eigen::MatrixXd coeffs = Eigen::MatrixXd::Zero(per_shell, shells);
  std::array<double, (kMaxDegree + 1) * (kMaxDegree + 1)> y{};
  const std::vector<double>& edges = config.shell_edges_m;
  SphericalHarmonicDescriptor d;
  for (const Vec3& p : points) {
    if (!p.allFinite()) continue;
    const double r = p.norm();
    if (r < edges.front() || r >= edges.back() || r <= 0.0) continue;
    int s = 0;
    while (r >= edges[s + 1]) ++s;
    real_spherical_harmonics(L, p / r, y.data());
    coeffs.col(s) += Eigen::Map<const Eigen::VectorXd>(y.data(), per_shell);
    ++d.num_points;
  }
  d.energies = Eigen::VectorXd::Zero(config.size());
  if (d.num_points == 0) return d;
  const double inv_n = 1.0 / d.num_points;
  for (int s = 0; s < shells; ++s) {
    for (int l = 0; l <= L; ++l) {
      // ‖a_l‖: the 2l + 1 coefficients of degree l are contiguous (sh_index(l, −l…l)).
      d.energies[s * (L + 1) + l] = inv_n * coeffs.col(s).segment(l * l, 2 * l + 1).norm();
    }
  }
  return d;
}

double descriptor_distance(const SphericalHarmonicDescriptor& a,
                           const SphericalHarmonicDescriptor& b) {
  EAROL_CHECK(a.energies.size() == b.energies.size(),
              "spherical-harmonic descriptors of different sizes: " << a.energies.size() << " vs "
                                                                    << b.energies.size());
  return (a.energies.cwiseSqrt() - b.energies.cwiseSqrt()).norm();
}

}  // namespace earol::lio
