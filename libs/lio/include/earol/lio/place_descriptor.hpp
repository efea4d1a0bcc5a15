#pragma once
/// \file
/// Rotation-invariant place descriptor of a local cloud from spherical harmonics (EAROL
/// section IV, "Relocalization Module"; issue 21).
///
/// The cloud around the sensor is cut into radial shells. On shell s the points define a
/// function on the unit sphere, f_s(u) = (1/N) Σ_{i ∈ s} δ(u − u_i) (N the number of points in
/// all shells), expanded in real spherical harmonics: a_lm = ∫ f_s Y_l^m = (1/N) Σ_i
/// Y_l^m(θ_i, φ_i), θ the polar angle from +z and φ the azimuth (docs/paper-notes.md: the paper's
/// second angle is the azimuth). A rotation R of the cloud maps the 2l + 1 coefficients of
/// degree l by an orthogonal matrix (the Wigner D-matrix in the real basis), so the energies
/// ‖a_l‖ = √(Σ_m a_lm²) do not change under any rotation: the descriptor is the vector of
/// ‖a_l‖ over shells and degrees l = 0…L. It needs no levelling and no yaw; the yaw is found
/// afterwards (Scan Context's column shift, then registration).

#include <Eigen/Core>
#include <vector>

#include "earol/lio/nav_state.hpp"

namespace earol::lio {

/// Parameters of the spherical-harmonic descriptor.
struct SphericalHarmonicConfig {
  int max_degree = 8;  ///< L: degrees 0…L are used (1 ≤ L ≤ 32)
  /// Radial shell boundaries [m], increasing: shell k holds the points with range in
  /// [edges[k], edges[k+1]); points nearer than the first edge (the airframe) or beyond the
  /// last are not used.
  std::vector<double> shell_edges_m = {0.5, 1.5, 2.5, 4.0, 6.0, 9.0, 13.0, 20.0, 40.0};

  int num_shells() const { return static_cast<int>(shell_edges_m.size()) - 1; }
  int size() const { return num_shells() * (max_degree + 1); }
  /// Throws earol::Error naming the offending field.
  void validate() const;
};

/// The per-shell, per-degree energies, shell-major: value(s, l) = energies[s·(L+1) + l].
struct SphericalHarmonicDescriptor {
  Eigen::VectorXd energies;
  int num_points = 0;  ///< points that fell into a shell
};

/// Index of Y_l^m in the arrays below: l² + l + m (m = −l…l).
constexpr int sh_index(int l, int m) { return l * l + l + m; }

/// Real spherical harmonics Y_l^m(u) for l = 0…max_degree at the unit vector `u`, orthonormal
/// on the sphere, without the Condon–Shortley phase (Y_1^1 = √(3/4π)·x, Y_1^{−1} = √(3/4π)·y,
/// Y_1^0 = √(3/4π)·z): Y_l^m = √2·N_lm P_l^m(cos θ)·cos(mφ) for m > 0, √2·N_l|m| P_l^|m|(cos θ)·
/// sin(|m|φ) for m < 0, N_l0 P_l(cos θ) for m = 0. `out` receives (max_degree + 1)² values,
/// indexed by sh_index. The normalised associated Legendre functions come from the stable
/// three-term recurrence in l (no factorials), and sin^m θ·(cos mφ, sin mφ) from the powers
/// of x + iy, so there is no atan2 and no singularity at the poles. Requires ‖u‖ = 1.
void real_spherical_harmonics(int max_degree, const Vec3& u, double* out);

/// The descriptor of `points` (any frame whose origin is the sensor; non-finite points and
/// points outside the shells are skipped).
SphericalHarmonicDescriptor spherical_harmonic_descriptor(const std::vector<Vec3>& points,
                                                          const SphericalHarmonicConfig& config);

/// Distance between two descriptors of the same config: the Euclidean distance of the square
/// roots of the energies (the root compresses the dynamic range between near, dense shells
/// and far, sparse ones). Throws earol::Error when the sizes differ.
double descriptor_distance(const SphericalHarmonicDescriptor& a,
                           const SphericalHarmonicDescriptor& b);

}  // namespace earol::lio
