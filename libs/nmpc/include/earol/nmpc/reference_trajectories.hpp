#pragma once
/// \file
/// Reference trajectories as core `Trajectory` objects: the figure-8 of the control
/// benchmark, and a least-squares smoothing fit through sampled positions (e.g. the TUM
/// poses of a real flight) so that p, v, a and j of a flown path can be fed to the
/// controllers.

#include <Eigen/Core>
#include <vector>

#include "earol/core/trajectory.hpp"

namespace earol::nmpc {

/// The quintic Hermite piece through (p, v, a) at τ = 0 and τ = T.
Trajectory::Coefficients hermite_quintic(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0,
                                         const Eigen::Vector3d& a0, const Eigen::Vector3d& p1,
                                         const Eigen::Vector3d& v1, const Eigen::Vector3d& a1,
                                         double T);

/// Lemniscate of Gerono-style figure-8 in a horizontal plane:
///   p(t) = c + (A sin θ, B sin 2θ, 0),  θ = ω t,
/// with ω chosen so that the peak speed (at the crossing, θ = 0) is `peak_speed_mps`.
struct FigureEight {
  Eigen::Vector3d center_world{0.0, 0.0, 1.5};  ///< [m]
  double half_length_m = 3.0;                   ///< A [m]
  double half_width_m = 1.5;                    ///< B [m]
  double peak_speed_mps = 3.0;                  ///< speed at the crossing [m/s]
  double laps = 2.0;                            ///< number of loops [-]
  double piece_duration_s = 0.1;                ///< Hermite piece length [s]

  double angular_rate_rads() const;
  /// Exact p, v, a, j at time t (for checks against the polynomial fit).
  void evaluate(double t_s, Eigen::Vector3d& p, Eigen::Vector3d& v, Eigen::Vector3d& a,
                Eigen::Vector3d& j) const;
  /// Quintic Hermite pieces through the exact p, v, a every `piece_duration_s`.
  Trajectory trajectory() const;
};

/// Options of the smoothing fit.
struct FitOptions {
  double knot_spacing_s = 0.2;  ///< uniform B-spline knot spacing [s]
  double smoothing = 1e-6;      ///< weight on the integrated squared jerk (relative) [-]
};

/// Least-squares uniform quintic B-spline (C⁴: continuous jerk) through (t_i, p_i), with a
/// small jerk penalty, converted into one polynomial piece per knot interval. Times must be
/// finite and strictly increasing, at least 2 s of data. The result starts at t = 0 with
/// `start_time_s()` = t_0.
Trajectory fit_trajectory(const std::vector<double>& t_s,
                          const std::vector<Eigen::Vector3d>& p_world,
                          const FitOptions& options = {});

}  // namespace earol::nmpc
