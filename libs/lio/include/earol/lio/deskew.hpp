#pragma once
/// \file
/// Motion compensation of a LiDAR scan: every point expressed in the IMU frame at the scan's
/// end time (FAST-LIO2; docs/paper-notes.md "Undistortion").
///
/// The IMU trajectory over the scan is a table of nodes (t_j, R_j, p_j, v_j) with the
/// motion (ω_j, a_j) held over [t_j, t_{j+1}]. Two ways to build it from the raw samples:
/// - piecewise constant (the FAST-LIO2 baseline): one node per IMU sample, the input over an
///   interval the mean of its two samples, as FAST-LIO2's back-propagation uses;
/// - Bézier (EAROL Eq. (5)): over consecutive IMU triples (k, k+1, k+2) the rate and the
///   specific force are quadratic Bézier curves with the control point chosen so that the
///   curve passes through the middle sample (docs/paper-notes.md: C = 2ω_m − (ω_k + ω_{k+2})/2 for
///   equal spacing; the general form for unequal spacing). Such a curve reproduces a
///   quadratic rate profile exactly. It is integrated with `substeps` midpoint steps per
///   IMU interval.
/// A point at τ then takes the node pose and moves it by the held motion over τ − t_j.

#include <Eigen/Core>
#include <vector>

#include "earol/core/sensor_data.hpp"
#include "earol/lio/nav_state.hpp"

namespace earol::lio {

/// One node of the IMU trajectory over a scan.
struct MotionNode {
  double t_s = 0.0;
  Mat3 R_world_imu = Mat3::Identity();
  Vec3 p_world_imu = Vec3::Zero();
  Vec3 v_world = Vec3::Zero();
  Vec3 omega_imu = Vec3::Zero();  ///< bias-corrected rate held after t_s [rad/s]
  Vec3 a_world = Vec3::Zero();    ///< world acceleration held after t_s (gravity added) [m/s²]
};

/// Quadratic Bézier through (t0, y0), (t1, y1), (t2, y2): the value at t (EAROL Eq. (5)
/// with the interpolating control point).
Vec3 bezier_through(double t0, const Vec3& y0, double t1, const Vec3& y1, double t2,
                    const Vec3& y2, double t);

/// Builds the node table from `imu` (time-ordered, at least 2 samples) starting from the
/// state `x0`, which holds at imu.front().stamp_s. Reuses `nodes`' memory.
void build_motion_table(const std::vector<ImuSample>& imu, const NavState& x0, bool bezier,
                        int substeps, std::vector<MotionNode>& nodes);

/// The IMU pose at time t from the table (extrapolates with the held motion at either end).
void pose_at(const std::vector<MotionNode>& nodes, double t_s, Mat3& R_world_imu,
             Vec3& p_world_imu);

/// Transforms the points p_imu (in the IMU frame at their own times t_s) into the IMU frame
/// at `t_end_s`, in place.
void deskew_points(const std::vector<MotionNode>& nodes, double t_end_s,
                   const std::vector<double>& t_s, std::vector<Vec3>& p_imu);

}  // namespace earol::lio
