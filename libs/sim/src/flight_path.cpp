// Kinematic flight paths: septic Hermite splines (C³) for position and yaw, attitude from
// differential flatness with exact derivatives by forward-mode differentiation in time.
#include "earol/sim/flight_path.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "earol/core/so3.hpp"
#include "rng.hpp"

namespace earol::sim {

namespace {

// A second-order jet in time: value, first and second derivative.
struct Jet {
  double v = 0.0, d = 0.0, dd = 0.0;
};
inline Jet operator+(Jet a, Jet b) { return {a.v + b.v, a.d + b.d, a.dd + b.dd}; }
inline Jet operator-(Jet a, Jet b) { return {a.v - b.v, a.d - b.d, a.dd - b.dd}; }
inline Jet operator*(Jet a, Jet b) {
  return {a.v * b.v, a.d * b.v + a.v * b.d, a.dd * b.v + 2.0 * a.d * b.d + a.v * b.dd};
}
inline Jet operator*(double s, Jet a) { return {s * a.v, s * a.d, s * a.dd}; }
inline Jet inv(Jet a) {
  const double f = 1.0 / a.v;
  // (1/a)' = −a'/a², (1/a)'' = 2a'²/a³ − a''/a²
  return {f, -a.d * f * f, 2.0 * a.d * a.d * f * f * f - a.dd * f * f};
}
inline Jet jsqrt(Jet a) {
  const double s = std::sqrt(a.v);
  // (√a)' = a'/(2√a), (√a)'' = a''/(2√a) − a'²/(4 a^{3/2})
  return {s, a.d / (2.0 * s), a.dd / (2.0 * s) - a.d * a.d / (4.0 * s * a.v)};
}
inline Jet jsin(Jet a) {
  const double s = std::sin(a.v), c = std::cos(a.v);
  return {s, c * a.d, c * a.dd - s * a.d * a.d};
}
inline Jet jcos(Jet a) {
  const double s = std::sin(a.v), c = std::cos(a.v);
  return {c, -s * a.d, -s * a.dd - c * a.d * a.d};
}

using JVec = std::array<Jet, 3>;
inline Jet dot(const JVec& a, const JVec& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline JVec cross(const JVec& a, const JVec& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline JVec scale(Jet s, const JVec& a) { return {s * a[0], s * a[1], s * a[2]}; }
inline JVec normalize(const JVec& a) { return scale(inv(jsqrt(dot(a, a))), a); }

// Septic Hermite piece: value and first three derivatives at both ends, over T.
Trajectory::Coefficients septic_hermite(const Eigen::Matrix<double, 3, 4>& d0,
                                        const Eigen::Matrix<double, 3, 4>& d1, double T) {
  // Normalised time u = τ/T: q(u) = Σ b_k u^k with q^(m)(0) = T^m d0_m, q^(m)(1) = T^m d1_m.
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r) {
    for (int k = 4; k < 8; ++k) {
      double f = 1.0;
      for (int j = 0; j < r; ++j) f *= (k - j);
      M(r, k - 4) = f;
    }
  }
  const Eigen::Matrix4d Minv = M.inverse();
  Trajectory::Coefficients c(3, 8);
  const double fact[4] = {1.0, 1.0, 2.0, 6.0};
  for (int dim = 0; dim < 3; ++dim) {
    double b[8];
    double Tm = 1.0;
    for (int m = 0; m < 4; ++m) {
      b[m] = d0(dim, m) * Tm / fact[m];
      Tm *= T;
    }
    // Right-hand side: end derivatives minus the contribution of b_0…b_3.
    Eigen::Vector4d rhs;
    Tm = 1.0;
    for (int r = 0; r < 4; ++r) {
      double known = 0.0;
      for (int k = r; k < 4; ++k) {
        double f = 1.0;
        for (int j = 0; j < r; ++j) f *= (k - j);
        known += f * b[k];
      }
      rhs[r] = d1(dim, r) * Tm - known;
      Tm *= T;
    }
    const Eigen::Vector4d hi = Minv * rhs;
    for (int k = 0; k < 4; ++k) b[4 + k] = hi[k];
    double Tk = 1.0;
    for (int k = 0; k < 8; ++k) {
      c(dim, k) = b[k] / Tk;
      Tk *= T;
    }
  }
  return c;
}

Eigen::Matrix<double, 3, 4> rest_at(const Eigen::Vector3d& p) {
  Eigen::Matrix<double, 3, 4> d = Eigen::Matrix<double, 3, 4>::Zero();
  d.col(0) = p;
  return d;
}

// Local weighted polynomial fit (degree 4, tricube weights) of samples (t_i, y_i) around tc,
// returning the value and first three derivatives at tc.
Eigen::Vector4d local_fit(const std::vector<double>& t, const std::vector<double>& y, double tc,
                          double half_window) {
  constexpr int kDeg = 4;
  Eigen::Matrix<double, kDeg + 1, kDeg + 1> A = Eigen::Matrix<double, kDeg + 1, kDeg + 1>::Zero();
  Eigen::Matrix<double, kDeg + 1, 1> b = Eigen::Matrix<double, kDeg + 1, 1>::Zero();
  auto lo = std::lower_bound(t.begin(), t.end(), tc - half_window);
  auto hi = std::upper_bound(t.begin(), t.end(), tc + half_window);
  int used = 0;
  for (auto it = lo; it != hi; ++it) {
    const std::size_t i = static_cast<std::size_t>(it - t.begin());
    const double u = (t[i] - tc) / half_window;
    const double w0 = 1.0 - std::abs(u * u * u);
    const double w = w0 * w0 * w0;
    if (w <= 0.0) continue;
    Eigen::Matrix<double, kDeg + 1, 1> phi;
    double pw = 1.0;
    for (int k = 0; k <= kDeg; ++k) {
      phi[k] = pw;
      pw *= u;
    }
    A += w * phi * phi.transpose();
    b += w * y[i] * phi;
    ++used;
  }
  Eigen::Vector4d out = Eigen::Vector4d::Zero();
  if (used < kDeg + 2) {
    // Too few samples: nearest value, no derivatives.
    const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(lo - t.begin()), t.size() - 1);
    out[0] = y[i];
    return out;
  }
  A.diagonal().array() += 1e-12;
  const Eigen::Matrix<double, kDeg + 1, 1> c = A.ldlt().solve(b);
  out[0] = c[0];
  out[1] = c[1] / half_window;
  out[2] = 2.0 * c[2] / (half_window * half_window);
  out[3] = 6.0 * c[3] / (half_window * half_window * half_window);
  return out;
}

Eigen::Vector4d yaw_rest(double yaw) { return Eigen::Vector4d(yaw, 0, 0, 0); }

}  // namespace

void FlightPathConfig::validate() const {
  EAROL_CHECK(cruise_speed_mps > 0.0 && cruise_speed_mps < 20.0,
              "flight path cruise_speed_mps must be in (0, 20), got " << cruise_speed_mps);
  EAROL_CHECK(takeoff_s > 0.0 && landing_s > 0.0,
              "flight path takeoff_s and landing_s must be positive");
  EAROL_CHECK(std::isfinite(ground_height_m), "flight path ground_height_m must be finite");
  EAROL_CHECK(gear_height_m >= 0.0, "flight path gear_height_m must be >= 0");
  EAROL_CHECK(knot_interval_s > 0.0, "flight path knot_interval_s must be positive");
  EAROL_CHECK(smoothing_window_s > 0.0, "flight path smoothing_window_s must be positive");
  EAROL_CHECK(min_altitude_m > 0.0, "flight path min_altitude_m must be positive");
}

PathPerturbation PathPerturbation::from_seed(std::uint64_t seed) {
  PathPerturbation p;
  if (seed == 0) return p;
  std::uint64_t rng = detail::mix_seed(seed, 0x70617468ULL);
  p.start_offset_m = Eigen::Vector2d(detail::uniform(rng, -0.2, 0.2), detail::uniform(rng, -0.2, 0.2));
  p.speed_scale = detail::uniform(rng, 0.95, 1.05);
  p.altitude_offset_m = detail::uniform(rng, -0.1, 0.1);
  return p;
}

FlightPath FlightPath::from_knots(const std::vector<double>& t_s,
                                  const std::vector<Eigen::Matrix<double, 3, 4>>& p_derivs,
                                  const std::vector<Eigen::Vector4d>& yaw_derivs) {
  EAROL_CHECK(t_s.size() >= 2 && p_derivs.size() == t_s.size() && yaw_derivs.size() == t_s.size(),
              "flight path needs at least 2 knots with matching derivative lists");
  FlightPath path;
  for (std::size_t i = 0; i + 1 < t_s.size(); ++i) {
    const double T = t_s[i + 1] - t_s[i];
    EAROL_CHECK(std::isfinite(T) && T > 0.0, "flight path knot times must increase: knot "
                                                 << i + 1 << " at " << t_s[i + 1]
                                                 << " s follows " << t_s[i] << " s");
    EAROL_CHECK(p_derivs[i].allFinite() && yaw_derivs[i].allFinite(),
                "flight path knot " << i << " is not finite");
    path.position_.add_piece(T, septic_hermite(p_derivs[i], p_derivs[i + 1], T));
    Eigen::Matrix<double, 3, 4> y0 = Eigen::Matrix<double, 3, 4>::Zero();
    Eigen::Matrix<double, 3, 4> y1 = Eigen::Matrix<double, 3, 4>::Zero();
    y0.row(0) = yaw_derivs[i].transpose();
    y1.row(0) = yaw_derivs[i + 1].transpose();
    path.yaw_.add_piece(T, septic_hermite(y0, y1, T));
  }
  return path;
}

FlightPath FlightPath::repeated(const FlightPath& lap, int laps, double transfer_s) {
  EAROL_CHECK(!lap.position_.empty(), "repeated flight path: the lap is empty");
  EAROL_CHECK(laps >= 1, "repeated flight path: laps must be >= 1, got " << laps);
  EAROL_CHECK(std::isfinite(transfer_s) && transfer_s > 0.0,
              "repeated flight path: transfer_s must be positive, got " << transfer_s);
  const double T = lap.duration_s();
  for (int order = 1; order <= 3; ++order) {
    EAROL_CHECK(lap.position_.derivative(0.0, order).norm() < 1e-6 &&
                    lap.position_.derivative(T, order).norm() < 1e-6 &&
                    std::abs(lap.yaw_.derivative(0.0, order).x()) < 1e-6 &&
                    std::abs(lap.yaw_.derivative(T, order).x()) < 1e-6,
                "repeated flight path: the lap must start and end at rest (derivative "
                    << order << " is not zero)");
  }
  FlightPath out = lap;
  const Eigen::Vector3d p_start = lap.position_.position(0.0);
  const Eigen::Vector3d p_end = lap.position_.position(T);
  double yaw_offset = 0.0;  // added to every later lap's yaw (multiples of 2π)
  for (int k = 1; k < laps; ++k) {
    const double yaw_end = lap.yaw(T) + yaw_offset;
    const double yaw_next = yaw_end + so3::wrap_angle(lap.yaw(0.0) - yaw_end);
    out.position_.add_piece(transfer_s, septic_hermite(rest_at(p_end), rest_at(p_start), transfer_s));
    Eigen::Matrix<double, 3, 4> y0 = Eigen::Matrix<double, 3, 4>::Zero();
    Eigen::Matrix<double, 3, 4> y1 = Eigen::Matrix<double, 3, 4>::Zero();
    y0(0, 0) = yaw_end;
    y1(0, 0) = yaw_next;
    out.yaw_.add_piece(transfer_s, septic_hermite(y0, y1, transfer_s));
    yaw_offset = yaw_next - lap.yaw(0.0);
    for (const Trajectory::Piece& piece : lap.position_.pieces()) {
      out.position_.add_piece(piece.duration_s, piece.coeffs);
    }
    for (const Trajectory::Piece& piece : lap.yaw_.pieces()) {
      Trajectory::Coefficients c = piece.coeffs;
      c(0, 0) += yaw_offset;
      out.yaw_.add_piece(piece.duration_s, c);
    }
  }
  return out;
}

double FlightPath::yaw(double t_s) const { return yaw_.position(t_s).x(); }

KinematicState FlightPath::evaluate(double t_s) const {
  EAROL_CHECK(!position_.empty(), "flight path is empty");
  KinematicState k;
  k.t_s = t_s;
  const double t = std::clamp(t_s, 0.0, position_.duration());
  k.p_world = position_.position(t);
  k.v_world = position_.velocity(t);
  k.a_world = position_.acceleration(t);
  const Eigen::Vector3d jerk = position_.jerk(t);
  const Eigen::Vector3d snap = position_.snap(t);
  const Jet psi{yaw_.position(t).x(), yaw_.velocity(t).x(), yaw_.acceleration(t).x()};
  // Differential flatness (Mellinger & Kumar 2011): body z along the thrust a + g·ẑ, body x
  // the heading projected orthogonal to it. Jets carry d/dt and d²/dt² exactly.
  JVec thrust;
  for (int i = 0; i < 3; ++i) thrust[i] = Jet{k.a_world[i], jerk[i], snap[i]};
  thrust[2].v += kGravity;
  const JVec zb = normalize(thrust);
  const JVec xc{jcos(psi), jsin(psi), Jet{}};
  const JVec yb = normalize(cross(zb, xc));
  const JVec xb = cross(yb, zb);
  Eigen::Matrix3d R, Rd, Rdd;
  const JVec* cols[3] = {&xb, &yb, &zb};
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) {
      R(r, c) = (*cols[c])[r].v;
      Rd(r, c) = (*cols[c])[r].d;
      Rdd(r, c) = (*cols[c])[r].dd;
    }
  }
  k.R_world_body = R;
  // Ṙ = R [ω]×  →  [ω]× = Rᵀ Ṙ;  d/dt [ω]× = Ṙᵀ Ṙ + Rᵀ R̈ (skew part taken for robustness).
  const Eigen::Matrix3d W = R.transpose() * Rd;
  const Eigen::Matrix3d Wd = Rd.transpose() * Rd + R.transpose() * Rdd;
  k.omega_body = so3::vee(0.5 * (W - W.transpose()));
  k.omega_dot_body = so3::vee(0.5 * (Wd - Wd.transpose()));
  return k;
}

FlightPath FlightPath::from_waypoints(const std::vector<Eigen::Vector3d>& waypoints_world,
                                      const FlightPathConfig& config) {
  config.validate();
  EAROL_CHECK(!waypoints_world.empty(), "flight path needs at least one waypoint");
  for (std::size_t i = 0; i < waypoints_world.size(); ++i) {
    EAROL_CHECK(waypoints_world[i].allFinite(), "waypoint " << i << " is not finite");
    EAROL_CHECK(waypoints_world[i].z() > config.ground_height_m + config.gear_height_m,
                "waypoint " << i << " (z = " << waypoints_world[i].z()
                            << " m) is not above the ground");
  }
  // Remove consecutive duplicates.
  std::vector<Eigen::Vector3d> wp;
  for (const Eigen::Vector3d& p : waypoints_world) {
    if (wp.empty() || (p - wp.back()).norm() > 1e-6) wp.push_back(p);
  }
  const double v = config.cruise_speed_mps;
  const double ground_z = config.ground_height_m + config.gear_height_m;

  std::vector<double> times;
  std::vector<Eigen::Matrix<double, 3, 4>> knots;
  std::vector<Eigen::Vector4d> yaws;
  auto heading_of = [](const Eigen::Vector3d& d, double fallback) {
    return std::hypot(d.x(), d.y()) > 1e-6 ? std::atan2(d.y(), d.x()) : fallback;
  };
  double yaw = wp.size() > 1 ? heading_of(wp[1] - wp[0], 0.0) : 0.0;
  auto push = [&](double t, const Eigen::Matrix<double, 3, 4>& k, double y) {
    // Unwrap yaw to the previous knot's.
    if (!yaws.empty()) {
      const double prev = yaws.back()[0];
      y = prev + so3::wrap_angle(y - prev);
    }
    times.push_back(t);
    knots.push_back(k);
    yaws.push_back(yaw_rest(y));
  };

  // Take-off: straight up from rest on the ground to rest at the first waypoint.
  double t = 0.0;
  push(t, rest_at(Eigen::Vector3d(wp[0].x(), wp[0].y(), ground_z)), yaw);
  t += config.takeoff_s;
  push(t, rest_at(wp[0]), yaw);

  // Straight legs at cruise speed; corners rounded between knots r before and after them,
  // passed at a speed that shrinks with the turn angle.
  Eigen::Vector3d pos = wp[0];
  double speed = 0.0;
  for (std::size_t i = 1; i < wp.size(); ++i) {
    const Eigen::Vector3d seg = wp[i] - wp[i - 1];
    const Eigen::Vector3d u = seg.normalized();
    const double seg_yaw = heading_of(seg, yaws.back()[0]);
    const bool last = i + 1 == wp.size();
    double r_out = 0.0, corner_speed = 0.0;
    Eigen::Vector3d u_next = u;
    if (!last) {
      u_next = (wp[i + 1] - wp[i]).normalized();
      const double cos_turn = std::clamp(u.dot(u_next), -1.0, 1.0);
      r_out = std::min({0.8, 0.3 * seg.norm(), 0.3 * (wp[i + 1] - wp[i]).norm()});
      corner_speed = v * std::max(0.25, 0.5 * (1.0 + cos_turn));
    }
    // Leg end: before the corner (or the last waypoint, at rest).
    const Eigen::Vector3d leg_end = last ? wp[i] : Eigen::Vector3d(wp[i] - r_out * u);
    const double leg_len = (leg_end - pos).norm();
    const double end_speed = last ? 0.0 : corner_speed;
    if (leg_len > 1e-6) {
      // The Hermite profile between two speeds with zero end accelerations covers the leg
      // in 2L/(v0 + v1); a leg started or ended at rest gets cruise speed in the middle via
      // a cruise knot when long enough.
      const double accel_len = std::min(0.5 * leg_len, 1.5 * v);
      const bool need_cruise = (speed < v || end_speed < v) && leg_len > 2.0 * accel_len + 1e-6 &&
                               leg_len > 1.0;
      if (need_cruise) {
        Eigen::Matrix<double, 3, 4> k = Eigen::Matrix<double, 3, 4>::Zero();
        // Accelerate to cruise over accel_len, cruise, decelerate to end_speed.
        const Eigen::Vector3d p_a = pos + (speed < v ? accel_len : 0.0) * u;
        const Eigen::Vector3d p_b = leg_end - (end_speed < v ? accel_len : 0.0) * u;
        if (speed < v) {
          t += 2.0 * accel_len / (speed + v);
          k.col(0) = p_a;
          k.col(1) = v * u;
          push(t, k, seg_yaw);
        }
        if ((p_b - p_a).norm() > 1e-6) {
          t += (p_b - p_a).norm() / v;
          k.col(0) = p_b;
          k.col(1) = v * u;
          push(t, k, seg_yaw);
        }
        if (end_speed < v) {
          t += 2.0 * accel_len / (v + end_speed);
        }
      } else {
        t += 2.0 * leg_len / std::max(speed + end_speed, 0.2 * v);
      }
      Eigen::Matrix<double, 3, 4> k = Eigen::Matrix<double, 3, 4>::Zero();
      k.col(0) = leg_end;
      k.col(1) = end_speed * u;
      push(t, k, seg_yaw);
    }
    pos = leg_end;
    speed = end_speed;
    if (!last) {
      // Round the corner: from r before it along u to r after it along u_next.
      const Eigen::Vector3d after = wp[i] + r_out * u_next;
      const double arc = (after - pos).norm();
      t += arc / std::max(corner_speed, 1e-3) * 1.15;
      Eigen::Matrix<double, 3, 4> k = Eigen::Matrix<double, 3, 4>::Zero();
      k.col(0) = after;
      k.col(1) = corner_speed * u_next;
      push(t, k, heading_of(u_next, seg_yaw));
      pos = after;
    } else if (leg_len <= 1e-6) {
      // Nothing to fly.
    }
  }
  // Landing: straight down from rest at the last waypoint.
  const double final_yaw = yaws.back()[0];
  t += config.landing_s;
  push(t, rest_at(Eigen::Vector3d(wp.back().x(), wp.back().y(), ground_z)), final_yaw);
  return from_knots(times, knots, yaws);
}

FlightPath FlightPath::from_poses(const std::vector<StampedPose>& poses,
                                  const Eigen::Vector3d& start_world,
                                  const FlightPathConfig& config) {
  config.validate();
  EAROL_CHECK(poses.size() >= 2, "trajectory needs at least 2 poses, got " << poses.size());
  EAROL_CHECK(start_world.allFinite(), "trajectory start point must be finite");
  for (std::size_t i = 0; i < poses.size(); ++i) {
    EAROL_CHECK(std::isfinite(poses[i].stamp_s) && poses[i].T_world_body.matrix().allFinite(),
                "trajectory pose " << i << " is not finite");
    if (i > 0) {
      EAROL_CHECK(poses[i].stamp_s > poses[i - 1].stamp_s,
                  "trajectory time goes backwards at pose " << i << " (" << poses[i].stamp_s
                                                            << " s after " << poses[i - 1].stamp_s
                                                            << " s)");
    }
  }
  const double span = poses.back().stamp_s - poses.front().stamp_s;
  EAROL_CHECK(span >= 2.0 * config.knot_interval_s,
              "trajectory too short (" << span << " s) for knots every " << config.knot_interval_s
                                       << " s");
  // Shift: first pose above start_world, lowest point min_altitude_m above the ground.
  double z_min = poses.front().T_world_body.translation().z();
  for (const StampedPose& p : poses) z_min = std::min(z_min, p.T_world_body.translation().z());
  const Eigen::Vector3d p0 = poses.front().T_world_body.translation();
  const Eigen::Vector3d shift =
      config.keep_poses_in_place
          ? Eigen::Vector3d::Zero()
          : Eigen::Vector3d(start_world.x() - p0.x(), start_world.y() - p0.y(),
                            config.ground_height_m + config.min_altitude_m - z_min);

  // Heading: the body x axis projected on the ground, when the body z axis is mostly up
  // (earol's FLU convention); otherwise (e.g. EuRoC's IMU frame) the direction of travel.
  std::size_t upright = 0;
  for (const StampedPose& p : poses) upright += p.T_world_body.linear()(2, 2) > 0.5 ? 1 : 0;
  const bool yaw_from_pose = upright * 10 >= poses.size() * 9;

  std::vector<double> t(poses.size());
  std::array<std::vector<double>, 4> y;
  for (auto& v : y) v.resize(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    t[i] = poses[i].stamp_s - poses.front().stamp_s;
    const Eigen::Vector3d p = poses[i].T_world_body.translation() + shift;
    for (int d = 0; d < 3; ++d) y[d][i] = p[d];
  }
  // Raw yaw per sample, unwrapped.
  double prev_yaw = 0.0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    double yaw = prev_yaw;
    if (yaw_from_pose) {
      const Eigen::Matrix3d& R = poses[i].T_world_body.linear();
      yaw = std::atan2(R(1, 0), R(0, 0));
    } else {
      // Direction of travel over ±0.25 s, held while slow.
      const auto lo = std::lower_bound(t.begin(), t.end(), t[i] - 0.25) - t.begin();
      const auto hi = (std::upper_bound(t.begin(), t.end(), t[i] + 0.25) - t.begin()) - 1;
      const double dt = t[hi] - t[lo];
      if (dt > 0.0) {
        const Eigen::Vector2d vel((y[0][hi] - y[0][lo]) / dt, (y[1][hi] - y[1][lo]) / dt);
        if (vel.norm() > 0.3) yaw = std::atan2(vel.y(), vel.x());
      }
    }
    y[3][i] = i == 0 ? yaw : prev_yaw + so3::wrap_angle(yaw - prev_yaw);
    prev_yaw = y[3][i];
  }
  if (!yaw_from_pose) {
    // Before the first fast motion, hold the first heading found.
    std::size_t first = 0;
    while (first + 1 < poses.size() && y[3][first] == 0.0) ++first;
    for (std::size_t i = 0; i < first; ++i) y[3][i] = y[3][first];
  }

  // Knots: local polynomial fits give position, velocity, acceleration and jerk. The degree-4
  // fit needs 6 samples in its window, also one-sided at the ends: sparse poses widen it to
  // 6 median spacings (the median is robust to a few gaps).
  std::vector<double> gaps(poses.size() - 1);
  for (std::size_t i = 1; i < poses.size(); ++i) gaps[i - 1] = t[i] - t[i - 1];
  std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
  const double half_window = std::max(config.smoothing_window_s, 6.0 * gaps[gaps.size() / 2]);
  std::vector<double> times;
  std::vector<Eigen::Matrix<double, 3, 4>> knots;
  std::vector<Eigen::Vector4d> yaws;
  const int n_knots = static_cast<int>(std::floor(span / config.knot_interval_s)) + 1;
  const double ground_z = config.ground_height_m + config.gear_height_m;
  for (int j = 0; j < n_knots; ++j) {
    const double tk = std::min(j * config.knot_interval_s, span);
    Eigen::Matrix<double, 3, 4> k;
    for (int d = 0; d < 3; ++d) k.row(d) = local_fit(t, y[d], tk, half_window).transpose();
    times.push_back(config.takeoff_s + tk);
    knots.push_back(k);
    yaws.push_back(local_fit(t, y[3], tk, half_window));
  }
  // Take-off from rest below the first knot, landing to rest below the last.
  times.insert(times.begin(), 0.0);
  knots.insert(knots.begin(), rest_at(Eigen::Vector3d(knots.front()(0, 0), knots.front()(1, 0), ground_z)));
  yaws.insert(yaws.begin(), yaw_rest(yaws.front()[0]));
  times.push_back(times.back() + config.landing_s);
  knots.push_back(rest_at(Eigen::Vector3d(knots.back()(0, 0), knots.back()(1, 0), ground_z)));
  yaws.push_back(yaw_rest(yaws.back()[0]));
  return from_knots(times, knots, yaws);
}

FlightPathPeaks flight_path_peaks(const FlightPath& path) {
  FlightPathPeaks peaks;
  const double duration = path.duration_s();
  const int n = static_cast<int>(std::ceil(duration / 0.01));
  for (int i = 0; i <= n; ++i) {
    const double ts = std::min(duration, 0.01 * i);
    const KinematicState s = path.evaluate(ts);
    const double rate = s.omega_body.norm();
    const double force = (s.a_world + Eigen::Vector3d(0.0, 0.0, kGravity)).norm();
    if (rate > peaks.max_body_rate_rads) {
      peaks.max_body_rate_rads = rate;
      peaks.max_body_rate_at_s = ts;
    }
    if (force > peaks.max_specific_force_mps2) {
      peaks.max_specific_force_mps2 = force;
      peaks.max_specific_force_at_s = ts;
    }
    peaks.max_speed_mps = std::max(peaks.max_speed_mps, s.v_world.norm());
  }
  return peaks;
}

void check_flight_feasible(const FlightPath& path, const FlightLimits& limits) {
  EAROL_CHECK(limits.max_body_rate_rads > 0.0 && limits.max_specific_force_mps2 > kGravity,
              "flight limits: the body rate must be > 0 and the specific force above 1 g");
  const double duration = path.duration_s();
  const int n = static_cast<int>(std::ceil(duration / 0.01));
  for (int i = 0; i <= n; ++i) {
    const double ts = std::min(duration, 0.01 * i);
    const KinematicState s = path.evaluate(ts);
    const double rate = s.omega_body.norm();
    const double force = (s.a_world + Eigen::Vector3d(0.0, 0.0, kGravity)).norm();
    if (!(rate <= limits.max_body_rate_rads)) {
      std::ostringstream m;
      m.precision(4);
      m << "path infeasible at t = " << ts << " s of the flight: body rate " << rate * 180.0 / kPi
        << " deg/s beyond the platform's " << limits.max_body_rate_rads * 180.0 / kPi
        << " deg/s (slow the path down or smooth it)";
      throw Error(m.str());
    }
    if (!(force <= limits.max_specific_force_mps2)) {
      std::ostringstream m;
      m.precision(4);
      m << "path infeasible at t = " << ts << " s of the flight: acceleration needs "
        << force << " m/s^2 of thrust beyond the platform's " << limits.max_specific_force_mps2
        << " m/s^2 (slow the path down or smooth it)";
      throw Error(m.str());
    }
  }
}

std::vector<std::string> FlightPath::builtin_names() { return {"maze", "outdoor", "open_field"}; }

FlightPath FlightPath::builtin(const std::string& name, std::uint64_t seed,
                               const FlightPathConfig& config_in) {
  FlightPathConfig config = config_in;
  std::vector<Eigen::Vector3d> wp;
  if (name == "maze") {
    // The corridor traverse of the paper's indoor run at about 1 m: east along the 12 m
    // corridor, north through the east room, west, south between the inner walls, west.
    const double z = 1.0;
    wp = {{1.0, 0.8, z}, {15.5, 0.8, z}, {15.5, 10.5, z}, {10.5, 10.5, z},
          {10.5, 3.0, z}, {7.0, 3.0, z}};
    config.cruise_speed_mps = config_in.cruise_speed_mps;
  } else if (name == "outdoor") {
    // A loop around the site at 2 m, passing the containers, vegetation and rings.
    const double z = 2.0;
    wp = {{-24, -24, z}, {24, -24, z}, {24, 24, z}, {-24, 24, z}, {-24, -22, z}};
    config.cruise_speed_mps = std::max(config_in.cruise_speed_mps, 2.0);
  } else if (name == "open_field") {
    // A wide loop at 1.5 m over the undulating ground (starts where the ground is at z = 0).
    const double z = 1.5;
    wp = {{0, 0, z}, {12, 0, z}, {12, 12, z}, {-12, 12, z}, {-12, -12, z}, {0, -12, z}, {0, -0.5, z}};
    config.cruise_speed_mps = std::max(config_in.cruise_speed_mps, 1.5);
  } else {
    std::ostringstream known;
    const auto names = builtin_names();
    for (std::size_t i = 0; i < names.size(); ++i) known << (i ? ", " : "") << names[i];
    throw Error("unknown flight path '" + name + "' (known: " + known.str() + ", or a TUM file)");
  }
  PathPerturbation pert = PathPerturbation::from_seed(seed);
  // open_field takes off and lands on the line x = 0 where its undulating ground is at z = 0.
  if (name == "open_field") pert.start_offset_m.x() = 0.0;
  for (Eigen::Vector3d& p : wp) {
    p.x() += pert.start_offset_m.x();
    p.y() += pert.start_offset_m.y();
    p.z() += pert.altitude_offset_m;
  }
  config.cruise_speed_mps *= pert.speed_scale;
  return from_waypoints(wp, config);
}

}  // namespace earol::sim
