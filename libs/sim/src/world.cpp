// World geometry: closed-form ray casts and distances of primitives, a BVH over the static
// shapes, a DDA over point-cloud voxels, an analytic (flat or undulating) ground.
#include "earol/sim/world.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "rng.hpp"

namespace earol::sim {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMinHitS = 1e-9;  // hits closer than this along the ray are ignored [m]

// Smallest root s > kMinHitS of a s² + 2 b s + c = 0 (half-b form, numerically stable).
// Writes both roots (s0 ≤ s1); returns false when there is no real root.
bool solve_quadratic(double a, double b, double c, double* s0, double* s1) {
  if (a <= 0.0) return false;
  const double disc = b * b - a * c;
  if (disc < 0.0) return false;
  const double sq = std::sqrt(disc);
  const double q = b > 0.0 ? -(b + sq) : -(b - sq);
  double r0 = q / a;
  double r1 = q != 0.0 ? c / q : r0;
  if (r0 > r1) std::swap(r0, r1);
  *s0 = r0;
  *s1 = r1;
  return true;
}

// Candidate hit: keep the nearest valid s.
struct Best {
  double s = kInf;
  Eigen::Vector3d n_local = Eigen::Vector3d::Zero();
  void offer(double s_new, double max_s, const Eigen::Vector3d& n) {
    if (s_new > kMinHitS && s_new <= max_s && s_new < s) {
      s = s_new;
      n_local = n;
    }
  }
};

// Intersections of a ray with the lateral surface of the infinite cylinder ρ = r about z,
// limited to |z| ≤ h.
void offer_cylinder_side(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double r, double h,
                         double max_s, Best* best) {
  const double a = d.x() * d.x() + d.y() * d.y();
  const double b = o.x() * d.x() + o.y() * d.y();
  const double c = o.x() * o.x() + o.y() * o.y() - r * r;
  double s0 = 0.0, s1 = 0.0;
  if (!solve_quadratic(a, b, c, &s0, &s1)) return;
  for (double s : {s0, s1}) {
    const double z = o.z() + s * d.z();
    if (std::abs(z) <= h) {
      best->offer(s, max_s, Eigen::Vector3d(o.x() + s * d.x(), o.y() + s * d.y(), 0.0) / r);
    }
  }
}

// Intersections with the planes z = ±h inside the annulus r_in ≤ ρ ≤ r_out.
void offer_caps(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double r_in, double r_out,
                double h, double max_s, Best* best) {
  if (d.z() == 0.0) return;
  for (double zc : {-h, h}) {
    const double s = (zc - o.z()) / d.z();
    const double x = o.x() + s * d.x();
    const double y = o.y() + s * d.y();
    const double rho2 = x * x + y * y;
    if (rho2 <= r_out * r_out && rho2 >= r_in * r_in) {
      best->offer(s, max_s, Eigen::Vector3d(0.0, 0.0, zc > 0.0 ? 1.0 : -1.0));
    }
  }
}

double sdf_box2(double qx, double qy) {
  const double ox = std::max(qx, 0.0), oy = std::max(qy, 0.0);
  return std::sqrt(ox * ox + oy * oy) + std::min(std::max(qx, qy), 0.0);
}

Eigen::AlignedBox3d shape_bounds(const Shape& s) {
  Eigen::Vector3d half = s.dims;
  switch (s.type) {
    case ShapeType::kBox: half = s.dims; break;
    case ShapeType::kCylinder: half = Eigen::Vector3d(s.dims.x(), s.dims.x(), s.dims.z()); break;
    case ShapeType::kSphere: half = Eigen::Vector3d::Constant(s.dims.x()); break;
    case ShapeType::kRing: half = Eigen::Vector3d(s.dims.x(), s.dims.x(), s.dims.z()); break;
  }
  // Bounds of the rotated local box: |R|·half about the centre.
  const Eigen::Matrix3d Rabs = s.T_world_shape.linear().cwiseAbs();
  const Eigen::Vector3d ext = Rabs * half;
  const Eigen::Vector3d c = s.T_world_shape.translation();
  return Eigen::AlignedBox3d(c - ext, c + ext);
}

double bounding_radius(const Shape& s) {
  switch (s.type) {
    case ShapeType::kBox: return s.dims.norm();
    case ShapeType::kCylinder: return std::hypot(s.dims.x(), s.dims.z());
    case ShapeType::kSphere: return s.dims.x();
    case ShapeType::kRing: return std::hypot(s.dims.x(), s.dims.z());
  }
  return 0.0;
}

// Slab test of a ray against an AABB given 1/d; returns entry distance or +inf.
inline double slab_entry(const double lo[3], const double hi[3], const Eigen::Vector3d& o,
                         const Eigen::Vector3d& inv_d, double max_s) {
  double t0 = 0.0, t1 = max_s;
  for (int k = 0; k < 3; ++k) {
    double a = (lo[k] - o[k]) * inv_d[k];
    double b = (hi[k] - o[k]) * inv_d[k];
    if (a > b) std::swap(a, b);
    // NaN (0·inf when the origin lies on a slab plane with d = 0) compares false: keep bounds.
    if (a > t0) t0 = a;
    if (b < t1) t1 = b;
    if (t0 > t1) return kInf;
  }
  return t0;
}

inline double box_distance_lb(const double lo[3], const double hi[3], const Eigen::Vector3d& p) {
  double d2 = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double e = std::max({lo[k] - p[k], 0.0, p[k] - hi[k]});
    d2 += e * e;
  }
  return std::sqrt(d2);
}

}  // namespace

// ---------------------------------------------------------------------------------- shapes

Shape Shape::box(const Eigen::Vector3d& center, const Eigen::Vector3d& size_m,
                 double reflectivity, double yaw_rad) {
  Shape s;
  s.type = ShapeType::kBox;
  s.T_world_shape = Eigen::Isometry3d::Identity();
  s.T_world_shape.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  s.T_world_shape.translation() = center;
  s.dims = 0.5 * size_m;
  s.reflectivity = reflectivity;
  s.validate();
  return s;
}

Shape Shape::cylinder(const Eigen::Vector3d& base_center, double radius_m, double height_m,
                      double reflectivity) {
  Shape s;
  s.type = ShapeType::kCylinder;
  s.T_world_shape = Eigen::Isometry3d::Identity();
  s.T_world_shape.translation() = base_center + Eigen::Vector3d(0, 0, 0.5 * height_m);
  s.dims = Eigen::Vector3d(radius_m, radius_m, 0.5 * height_m);
  s.reflectivity = reflectivity;
  s.validate();
  return s;
}

Shape Shape::sphere(const Eigen::Vector3d& center, double radius_m, double reflectivity) {
  Shape s;
  s.type = ShapeType::kSphere;
  s.T_world_shape = Eigen::Isometry3d::Identity();
  s.T_world_shape.translation() = center;
  s.dims = Eigen::Vector3d(radius_m, radius_m, radius_m);
  s.reflectivity = reflectivity;
  s.validate();
  return s;
}

Shape Shape::ring(const Eigen::Vector3d& center, const Eigen::Vector3d& axis, double diameter_m,
                  double band_m, double thickness_m, double reflectivity) {
  EAROL_CHECK(axis.allFinite() && axis.norm() > 1e-12, "ring axis must be a non-zero vector");
  Shape s;
  s.type = ShapeType::kRing;
  s.T_world_shape = Eigen::Isometry3d::Identity();
  s.T_world_shape.linear() =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis.normalized())
          .toRotationMatrix();
  s.T_world_shape.translation() = center;
  s.dims = Eigen::Vector3d(0.5 * diameter_m, 0.5 * diameter_m - thickness_m, 0.5 * band_m);
  s.reflectivity = reflectivity;
  s.validate();
  return s;
}

void Shape::validate() const {
  EAROL_CHECK(T_world_shape.matrix().allFinite(), "shape pose must be finite");
  EAROL_CHECK(dims.allFinite(), "shape dimensions must be finite");
  EAROL_CHECK(reflectivity >= 0.0 && reflectivity <= 1.0,
              "shape reflectivity must be in [0, 1], got " << reflectivity);
  switch (type) {
    case ShapeType::kBox:
      EAROL_CHECK((dims.array() > 0.0).all(), "box size must be positive, got " << 2 * dims.transpose());
      break;
    case ShapeType::kCylinder:
      EAROL_CHECK(dims.x() > 0.0 && dims.z() > 0.0,
                  "cylinder radius and height must be positive, got " << dims.x() << ", "
                                                                      << 2 * dims.z());
      break;
    case ShapeType::kSphere:
      EAROL_CHECK(dims.x() > 0.0, "sphere radius must be positive, got " << dims.x());
      break;
    case ShapeType::kRing:
      EAROL_CHECK(dims.x() > 0.0 && dims.y() >= 0.0 && dims.y() < dims.x() && dims.z() > 0.0,
                  "ring needs diameter > 0, 0 < thickness <= radius and band > 0 (outer radius "
                      << dims.x() << ", inner radius " << dims.y() << ", band " << 2 * dims.z()
                      << ")");
      break;
  }
}

bool intersect_shape(const Shape& shape, const Eigen::Vector3d& origin,
                     const Eigen::Vector3d& dir_unit, double max_s, double* s_out,
                     Eigen::Vector3d* normal_world) {
  const Eigen::Matrix3d& R = shape.T_world_shape.linear();
  const Eigen::Vector3d o = R.transpose() * (origin - shape.T_world_shape.translation());
  const Eigen::Vector3d d = R.transpose() * dir_unit;
  Best best;
  const Eigen::Vector3d& e = shape.dims;
  switch (shape.type) {
    case ShapeType::kBox: {
      double t0 = -kInf, t1 = kInf;
      int axis0 = 0, axis1 = 0;
      for (int k = 0; k < 3; ++k) {
        if (d[k] == 0.0) {
          if (std::abs(o[k]) > e[k]) return false;
          continue;
        }
        double a = (-e[k] - o[k]) / d[k];
        double b = (e[k] - o[k]) / d[k];
        if (a > b) std::swap(a, b);
        if (a > t0) { t0 = a; axis0 = k; }
        if (b < t1) { t1 = b; axis1 = k; }
      }
      if (t0 > t1) return false;
      Eigen::Vector3d n0 = Eigen::Vector3d::Zero(), n1 = Eigen::Vector3d::Zero();
      n0[axis0] = d[axis0] > 0.0 ? -1.0 : 1.0;
      n1[axis1] = d[axis1] > 0.0 ? -1.0 : 1.0;
      best.offer(t0, max_s, n0);
      if (best.s == kInf) best.offer(t1, max_s, n1);
      break;
    }
    case ShapeType::kSphere: {
      double s0 = 0.0, s1 = 0.0;
      if (!solve_quadratic(1.0, o.dot(d), o.squaredNorm() - e.x() * e.x(), &s0, &s1)) return false;
      best.offer(s0, max_s, (o + s0 * d) / e.x());
      if (best.s == kInf) best.offer(s1, max_s, (o + s1 * d) / e.x());
      break;
    }
    case ShapeType::kCylinder:
      offer_cylinder_side(o, d, e.x(), e.z(), max_s, &best);
      offer_caps(o, d, 0.0, e.x(), e.z(), max_s, &best);
      break;
    case ShapeType::kRing:
      offer_cylinder_side(o, d, e.x(), e.z(), max_s, &best);
      if (e.y() > 0.0) offer_cylinder_side(o, d, e.y(), e.z(), max_s, &best);
      offer_caps(o, d, e.y(), e.x(), e.z(), max_s, &best);
      break;
  }
  if (best.s == kInf) return false;
  *s_out = best.s;
  if (normal_world) {
    Eigen::Vector3d n = R * best.n_local;
    if (n.dot(dir_unit) > 0.0) n = -n;  // face the ray (also for exits from inside)
    *normal_world = n;
  }
  return true;
}

double shape_distance(const Shape& shape, const Eigen::Vector3d& p_world) {
  const Eigen::Vector3d p =
      shape.T_world_shape.linear().transpose() * (p_world - shape.T_world_shape.translation());
  const Eigen::Vector3d& e = shape.dims;
  switch (shape.type) {
    case ShapeType::kBox: {
      const Eigen::Vector3d q = p.cwiseAbs() - e;
      return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
    }
    case ShapeType::kSphere: return p.norm() - e.x();
    case ShapeType::kCylinder:
      return sdf_box2(std::hypot(p.x(), p.y()) - e.x(), std::abs(p.z()) - e.z());
    case ShapeType::kRing: {
      // Meridian half-plane: the band is the rectangle [r_in, r_out] × [−h, h] in (ρ, z).
      const double rho = std::hypot(p.x(), p.y());
      const double rc = 0.5 * (e.x() + e.y());
      const double half_t = 0.5 * (e.x() - e.y());
      return sdf_box2(std::abs(rho - rc) - half_t, std::abs(p.z()) - e.z());
    }
  }
  return kInf;
}

// ---------------------------------------------------------------------------------- ground

double GroundConfig::height_at(double x, double y) const {
  if (amplitude_m == 0.0) return height_m;
  const double k = 2.0 * kPi / wavelength_m;
  return height_m + amplitude_m * std::sin(k * x) * std::cos(k * y / 1.37);
}

void GroundConfig::validate() const {
  EAROL_CHECK(std::isfinite(height_m), "ground.height_m must be finite");
  EAROL_CHECK(std::isfinite(amplitude_m) && amplitude_m >= 0.0,
              "ground.amplitude_m must be >= 0, got " << amplitude_m);
  EAROL_CHECK(std::isfinite(wavelength_m) && wavelength_m > 0.0,
              "ground.wavelength_m must be positive, got " << wavelength_m);
  EAROL_CHECK(reflectivity >= 0.0 && reflectivity <= 1.0,
              "ground.reflectivity must be in [0, 1], got " << reflectivity);
  // Gentle undulation only: the slope bound keeps ray marching and distances meaningful.
  EAROL_CHECK(amplitude_m * 2.0 * kPi / wavelength_m <= 0.5,
              "ground undulation too steep (amplitude " << amplitude_m << " m over wavelength "
                                                        << wavelength_m << " m)");
}

namespace {

Eigen::Vector2d ground_gradient(const GroundConfig& g, double x, double y) {
  if (g.amplitude_m == 0.0) return Eigen::Vector2d::Zero();
  const double k = 2.0 * kPi / g.wavelength_m;
  const double ky = k / 1.37;
  return Eigen::Vector2d(g.amplitude_m * k * std::cos(k * x) * std::cos(ky * y),
                         -g.amplitude_m * ky * std::sin(k * x) * std::sin(ky * y));
}

bool raycast_ground(const GroundConfig& g, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                    double max_s, double* s_out, Eigen::Vector3d* n_out) {
  if (!g.enabled) return false;
  if (g.amplitude_m == 0.0) {
    if (d.z() == 0.0) return false;
    const double s = (g.height_m - o.z()) / d.z();
    if (s <= kMinHitS || s > max_s) return false;
    *s_out = s;
    *n_out = Eigen::Vector3d(0, 0, d.z() < 0.0 ? 1.0 : -1.0);
    return true;
  }
  // Undulating: march on f(s) = z(s) − H(x(s), y(s)) with steps f/L (L bounds |f'|), which
  // cannot jump over the first root; then bisect the bracket to 1e-12 m.
  const double k = 2.0 * kPi / g.wavelength_m;
  const double L = std::abs(d.z()) + g.amplitude_m * k * (std::abs(d.x()) + std::abs(d.y()) / 1.37);
  auto f = [&](double s) {
    return o.z() + s * d.z() - g.height_at(o.x() + s * d.x(), o.y() + s * d.y());
  };
  const double f0 = f(0.0);
  if (f0 == 0.0) return false;
  const double sign = f0 > 0.0 ? 1.0 : -1.0;
  // Quick rejection: above the highest ground and moving up (or below the lowest, down).
  if (sign > 0.0 && o.z() > g.height_m + g.amplitude_m && d.z() >= 0.0) return false;
  if (sign < 0.0 && o.z() < g.height_m - g.amplitude_m && d.z() <= 0.0) return false;
  double s_prev = 0.0, s = 0.0, fs = f0;
  while (true) {
    const double step = std::max(std::abs(fs) / L, 1e-4);
    s_prev = s;
    s = s + step;
    if (s > max_s) {
      s = max_s;
      fs = f(s);
      if (sign * fs > 0.0) return false;
      break;
    }
    fs = f(s);
    if (sign * fs <= 0.0) break;
  }
  double lo = s_prev, hi = s;
  for (int it = 0; it < 200 && hi - lo > 1e-12; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (sign * f(mid) > 0.0) lo = mid; else hi = mid;
  }
  const double sh = 0.5 * (lo + hi);
  if (sh <= kMinHitS) return false;
  *s_out = sh;
  const Eigen::Vector2d grad = ground_gradient(g, o.x() + sh * d.x(), o.y() + sh * d.y());
  Eigen::Vector3d n(-grad.x(), -grad.y(), 1.0);
  n.normalize();
  if (n.dot(d) > 0.0) n = -n;
  *n_out = n;
  return true;
}

double ground_distance(const GroundConfig& g, const Eigen::Vector3d& p) {
  if (!g.enabled) return kInf;
  const double gap = p.z() - g.height_at(p.x(), p.y());
  if (g.amplitude_m == 0.0) return gap;
  const Eigen::Vector2d grad = ground_gradient(g, p.x(), p.y());
  return gap / std::sqrt(1.0 + grad.squaredNorm());
}

}  // namespace

// ------------------------------------------------------------------ acceleration structure

struct World::Accel {
  struct Node {
    double lo[3], hi[3];
    int start = 0;   // leaf: first index into order; inner: index of the right child
    int count = 0;   // leaf: number of shapes (> 0); inner: 0 (left child = this + 1)
  };
  std::vector<Node> nodes;
  std::vector<int> order;

  struct Dynamic {
    Shape shape;  // in the object frame
    PoseFunction T_world_object;
    double radius = 0.0;  // bounding sphere about the object-frame shape centre
  };
  std::vector<Dynamic> dynamics;

  // Point-cloud voxels: a dense occupancy bitset over a bounding grid.
  double voxel_m = 0.0;
  double voxel_reflectivity = 0.4;
  Eigen::Vector3d grid_origin = Eigen::Vector3d::Zero();
  Eigen::Vector3i grid_size = Eigen::Vector3i::Zero();
  std::vector<std::uint64_t> bits;
  std::size_t voxel_count = 0;

  bool occupied(int x, int y, int z) const {
    if (x < 0 || y < 0 || z < 0 || x >= grid_size.x() || y >= grid_size.y() || z >= grid_size.z())
      return false;
    const std::size_t idx = (static_cast<std::size_t>(z) * grid_size.y() + y) * grid_size.x() + x;
    return (bits[idx >> 6] >> (idx & 63)) & 1ULL;
  }

  void build(const std::vector<Shape>& shapes) {
    nodes.clear();
    order.resize(shapes.size());
    for (std::size_t i = 0; i < shapes.size(); ++i) order[i] = static_cast<int>(i);
    std::vector<Eigen::AlignedBox3d> boxes(shapes.size());
    std::vector<Eigen::Vector3d> centers(shapes.size());
    for (std::size_t i = 0; i < shapes.size(); ++i) {
      boxes[i] = shape_bounds(shapes[i]);
      centers[i] = boxes[i].center();
    }
    if (!shapes.empty()) build_node(0, static_cast<int>(shapes.size()), boxes, centers);
  }

  int build_node(int begin, int end, const std::vector<Eigen::AlignedBox3d>& boxes,
                 const std::vector<Eigen::Vector3d>& centers) {
    const int index = static_cast<int>(nodes.size());
    nodes.emplace_back();
    Eigen::AlignedBox3d box;
    Eigen::AlignedBox3d cbox;
    for (int i = begin; i < end; ++i) {
      box.extend(boxes[order[i]]);
      cbox.extend(centers[order[i]]);
    }
    for (int k = 0; k < 3; ++k) {
      nodes[index].lo[k] = box.min()[k];
      nodes[index].hi[k] = box.max()[k];
    }
    const int n = end - begin;
    if (n <= 2) {
      nodes[index].start = begin;
      nodes[index].count = n;
      return index;
    }
    // Median split along the longest axis of the centres.
    int axis = 0;
    cbox.sizes().maxCoeff(&axis);
    const int mid = begin + n / 2;
    std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                     [&](int a, int b) {
                       return centers[a][axis] < centers[b][axis] ||
                              (centers[a][axis] == centers[b][axis] && a < b);
                     });
    build_node(begin, mid, boxes, centers);
    const int right = build_node(mid, end, boxes, centers);
    nodes[index].start = right;
    nodes[index].count = 0;
    return index;
  }

  bool raycast_voxels(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_s,
                      double* s_out, Eigen::Vector3d* n_out) const {
    if (voxel_count == 0) return false;
    // Enter the grid's box.
    const Eigen::Vector3d lo = grid_origin;
    const Eigen::Vector3d hi = grid_origin + voxel_m * grid_size.cast<double>();
    double t0 = 0.0, t1 = max_s;
    int entry_axis = -1;
    for (int k = 0; k < 3; ++k) {
      if (d[k] == 0.0) {
        if (o[k] < lo[k] || o[k] > hi[k]) return false;
        continue;
      }
      double a = (lo[k] - o[k]) / d[k], b = (hi[k] - o[k]) / d[k];
      if (a > b) std::swap(a, b);
      if (a > t0) { t0 = a; entry_axis = k; }
      t1 = std::min(t1, b);
    }
    if (t0 > t1) return false;
    // Amanatides–Woo traversal from the entry point.
    const Eigen::Vector3d pe = o + t0 * d;
    Eigen::Vector3i cell;
    Eigen::Vector3i step;
    Eigen::Vector3d t_max, t_delta;
    for (int k = 0; k < 3; ++k) {
      int c = static_cast<int>(std::floor((pe[k] - lo[k]) / voxel_m));
      c = std::clamp(c, 0, grid_size[k] - 1);
      cell[k] = c;
      if (d[k] > 0.0) {
        step[k] = 1;
        t_max[k] = (lo[k] + (c + 1) * voxel_m - o[k]) / d[k];
        t_delta[k] = voxel_m / d[k];
      } else if (d[k] < 0.0) {
        step[k] = -1;
        t_max[k] = (lo[k] + c * voxel_m - o[k]) / d[k];
        t_delta[k] = -voxel_m / d[k];
      } else {
        step[k] = 0;
        t_max[k] = kInf;
        t_delta[k] = kInf;
      }
    }
    double t_cell = t0;
    int axis = entry_axis;
    while (t_cell <= t1) {
      if (occupied(cell.x(), cell.y(), cell.z())) {
        if (t_cell <= kMinHitS) {
          // Origin inside an occupied voxel: no surface to see from inside.
          return false;
        }
        *s_out = t_cell;
        Eigen::Vector3d n = Eigen::Vector3d::Zero();
        if (axis >= 0) n[axis] = d[axis] > 0.0 ? -1.0 : 1.0;
        *n_out = n;
        return true;
      }
      t_max.minCoeff(&axis);
      t_cell = t_max[axis];
      cell[axis] += step[axis];
      if (cell[axis] < 0 || cell[axis] >= grid_size[axis]) return false;
      t_max[axis] += t_delta[axis];
    }
    return false;
  }

  double voxel_distance(const Eigen::Vector3d& p) const {
    if (voxel_count == 0) return kInf;
    // Search growing cubic shells around p's cell until no closer voxel can exist.
    const Eigen::Vector3d rel = (p - grid_origin) / voxel_m;
    const Eigen::Vector3i c(static_cast<int>(std::floor(rel.x())), static_cast<int>(std::floor(rel.y())),
                            static_cast<int>(std::floor(rel.z())));
    double best = kInf;
    const int max_r = std::max({grid_size.x(), grid_size.y(), grid_size.z()}) +
                      static_cast<int>(std::ceil(std::max(0.0, box_outside(p) / voxel_m))) + 1;
    for (int r = 0; r <= max_r; ++r) {
      // Voxels in shell r are at least (r − 1)·voxel away.
      if (best < (r - 1) * voxel_m) break;
      for (int z = c.z() - r; z <= c.z() + r; ++z) {
        for (int y = c.y() - r; y <= c.y() + r; ++y) {
          const bool face = std::abs(z - c.z()) == r || std::abs(y - c.y()) == r;
          for (int x = c.x() - r; x <= c.x() + r; x += (face ? 1 : 2 * r)) {
            if (occupied(x, y, z)) {
              double cube_lo[3], cube_hi[3];
              const int ijk[3] = {x, y, z};
              for (int k = 0; k < 3; ++k) {
                cube_lo[k] = grid_origin[k] + ijk[k] * voxel_m;
                cube_hi[k] = cube_lo[k] + voxel_m;
              }
              best = std::min(best, box_distance_lb(cube_lo, cube_hi, p));
            }
            if (r == 0) break;
          }
        }
      }
    }
    return best;
  }

  double box_outside(const Eigen::Vector3d& p) const {
    double lo[3], hi[3];
    for (int k = 0; k < 3; ++k) {
      lo[k] = grid_origin[k];
      hi[k] = grid_origin[k] + voxel_m * grid_size[k];
    }
    return box_distance_lb(lo, hi, p);
  }
};

// ----------------------------------------------------------------------------------- world

World::World() : accel_(std::make_unique<Accel>()) {}
World::~World() = default;
World::World(const World& other)
    : info_(other.info_), ground_(other.ground_), shapes_(other.shapes_),
      accel_(std::make_unique<Accel>(*other.accel_)) {}
World& World::operator=(const World& other) {
  if (this != &other) {
    info_ = other.info_;
    ground_ = other.ground_;
    shapes_ = other.shapes_;
    accel_ = std::make_unique<Accel>(*other.accel_);
  }
  return *this;
}
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

void World::set_ground(const GroundConfig& ground) {
  ground.validate();
  ground_ = ground;
}

int World::add(const Shape& shape) {
  shape.validate();
  shapes_.push_back(shape);
  rebuild();
  return static_cast<int>(shapes_.size()) - 1;
}

void World::add(const std::vector<Shape>& shapes) {
  for (const Shape& s : shapes) s.validate();
  shapes_.insert(shapes_.end(), shapes.begin(), shapes.end());
  rebuild();
}

void World::add_vegetation(const Eigen::Vector2d& center_xy, double radius_m, int count,
                           std::uint64_t seed, double reflectivity) {
  EAROL_CHECK(center_xy.allFinite(), "vegetation centre must be finite");
  EAROL_CHECK(radius_m > 0.0 && std::isfinite(radius_m),
              "vegetation radius_m must be positive, got " << radius_m);
  EAROL_CHECK(count > 0 && count <= 100000, "vegetation count must be in 1…100000, got " << count);
  std::uint64_t rng = detail::mix_seed(seed, 0x7665676574ULL);
  std::vector<Shape> plants;
  for (int i = 0; i < count; ++i) {
    // Uniform in the disc.
    const double r = radius_m * std::sqrt(detail::uniform01(rng));
    const double a = 2.0 * kPi * detail::uniform01(rng);
    const Eigen::Vector2d xy = center_xy + r * Eigen::Vector2d(std::cos(a), std::sin(a));
    const double ground = ground_.height_at(xy.x(), xy.y());
    const bool tree = detail::uniform01(rng) < 0.55;
    if (tree) {
      // Trunk and a crown of two or three overlapping spheres: foliage to scan, not a wall.
      const double height = detail::uniform(rng, 2.5, 5.0);
      const double trunk_r = detail::uniform(rng, 0.08, 0.18);
      const double crown_r = detail::uniform(rng, 0.8, 1.6);
      plants.push_back(Shape::cylinder(Eigen::Vector3d(xy.x(), xy.y(), ground - 0.1), trunk_r,
                                       height - 0.5 * crown_r + 0.1, std::min(1.0, reflectivity * 0.9)));
      const int blobs = 2 + static_cast<int>(detail::uniform01(rng) * 2.0);
      for (int b = 0; b < blobs; ++b) {
        const Eigen::Vector3d off(detail::uniform(rng, -0.5, 0.5) * crown_r,
                                  detail::uniform(rng, -0.5, 0.5) * crown_r,
                                  detail::uniform(rng, -0.2, 0.4) * crown_r);
        plants.push_back(Shape::sphere(Eigen::Vector3d(xy.x(), xy.y(), ground + height) + off,
                                       crown_r * detail::uniform(rng, 0.6, 1.0), reflectivity));
      }
    } else {
      const double bush_r = detail::uniform(rng, 0.3, 0.8);
      plants.push_back(Shape::sphere(Eigen::Vector3d(xy.x(), xy.y(), ground + 0.4 * bush_r),
                                     bush_r, reflectivity));
    }
  }
  add(plants);
}

int World::add_dynamic(const Shape& shape_in_object, PoseFunction T_world_object) {
  shape_in_object.validate();
  EAROL_CHECK(static_cast<bool>(T_world_object), "dynamic object needs a pose function");
  Accel::Dynamic dyn;
  dyn.shape = shape_in_object;
  dyn.T_world_object = std::move(T_world_object);
  dyn.radius = bounding_radius(shape_in_object);
  accel_->dynamics.push_back(std::move(dyn));
  return kDynamicIdBase + static_cast<int>(accel_->dynamics.size()) - 1;
}

void World::add_point_cloud(const std::vector<Eigen::Vector3f>& points_world, double voxel_m,
                            double reflectivity) {
  EAROL_CHECK(!points_world.empty(), "point-cloud world has no points");
  EAROL_CHECK(voxel_m > 0.0 && std::isfinite(voxel_m),
              "point-cloud voxel size must be positive, got " << voxel_m);
  EAROL_CHECK(reflectivity >= 0.0 && reflectivity <= 1.0,
              "point-cloud reflectivity must be in [0, 1], got " << reflectivity);
  EAROL_CHECK(accel_->voxel_count == 0, "a world holds at most one point cloud");
  Eigen::AlignedBox3d box;
  for (std::size_t i = 0; i < points_world.size(); ++i) {
    const Eigen::Vector3f& p = points_world[i];
    EAROL_CHECK(p.allFinite(), "point-cloud point " << i << " is not finite");
    box.extend(p.cast<double>());
  }
  Accel& a = *accel_;
  a.voxel_m = voxel_m;
  a.voxel_reflectivity = reflectivity;
  a.grid_origin = (box.min().array() / voxel_m).floor().matrix() * voxel_m;
  const Eigen::Vector3d extent = (box.max() - a.grid_origin) / voxel_m;
  for (int k = 0; k < 3; ++k) a.grid_size[k] = static_cast<int>(std::floor(extent[k])) + 1;
  const double cells = static_cast<double>(a.grid_size.x()) * a.grid_size.y() * a.grid_size.z();
  EAROL_CHECK(cells <= 4.0e9, "point-cloud world too large for voxel " << voxel_m << " m ("
                                  << cells << " cells): use a larger voxel");
  a.bits.assign(static_cast<std::size_t>(cells / 64.0) + 1, 0ULL);
  a.voxel_count = 0;
  for (const Eigen::Vector3f& pf : points_world) {
    const Eigen::Vector3d rel = (pf.cast<double>() - a.grid_origin) / voxel_m;
    int ijk[3];
    for (int k = 0; k < 3; ++k) ijk[k] = std::clamp(static_cast<int>(std::floor(rel[k])), 0, a.grid_size[k] - 1);
    const std::size_t idx =
        (static_cast<std::size_t>(ijk[2]) * a.grid_size.y() + ijk[1]) * a.grid_size.x() + ijk[0];
    const std::uint64_t bit = 1ULL << (idx & 63);
    if (!(a.bits[idx >> 6] & bit)) {
      a.bits[idx >> 6] |= bit;
      ++a.voxel_count;
    }
  }
}

void World::rebuild() { accel_->build(shapes_); }

std::size_t World::dynamic_count() const { return accel_->dynamics.size(); }
std::size_t World::voxel_count() const { return accel_->voxel_count; }

Shape World::dynamic_shape_at(std::size_t k, double t_s) const {
  EAROL_CHECK(k < accel_->dynamics.size(), "dynamic object " << k << " does not exist");
  const Accel::Dynamic& dyn = accel_->dynamics[k];
  Shape s = dyn.shape;
  s.T_world_shape = dyn.T_world_object(t_s) * dyn.shape.T_world_shape;
  return s;
}

void World::place_dynamics(double t_s, std::vector<Shape>* placed) const {
  placed->resize(accel_->dynamics.size());
  for (std::size_t k = 0; k < accel_->dynamics.size(); ++k) {
    const Accel::Dynamic& dyn = accel_->dynamics[k];
    Shape& s = (*placed)[k];
    s = dyn.shape;
    s.T_world_shape = dyn.T_world_object(t_s) * dyn.shape.T_world_shape;
  }
}

bool World::line_of_sight(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double stop_short_m,
                          double t_s) const {
  EAROL_CHECK(from.allFinite() && to.allFinite(), "World::line_of_sight: non-finite end point");
  const Eigen::Vector3d d = to - from;
  const double r = d.norm();
  if (r <= stop_short_m) return true;
  return !raycast(from, d / r, r - std::max(0.0, stop_short_m), t_s, nullptr);
}

bool World::raycast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir_unit,
                    double max_range_m, double t_s, RayHit* hit) const {
  std::vector<Shape> placed;
  place_dynamics(t_s, &placed);
  return raycast_placed(origin, dir_unit, max_range_m, placed, hit);
}

bool World::raycast_placed(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir_unit,
                           double max_range_m, const std::vector<Shape>& placed_dynamics,
                           RayHit* hit) const {
  EAROL_ASSERT(std::abs(dir_unit.norm() - 1.0) < 1e-6);
  EAROL_ASSERT(placed_dynamics.size() == accel_->dynamics.size());
  double best_s = max_range_m;
  int best_id = std::numeric_limits<int>::min();
  Eigen::Vector3d best_n = Eigen::Vector3d::UnitZ();
  double best_refl = 0.0;
  double s = 0.0;
  Eigen::Vector3d n;

  if (raycast_ground(ground_, origin, dir_unit, best_s, &s, &n)) {
    best_s = s;
    best_id = kGroundId;
    best_n = n;
    best_refl = ground_.reflectivity;
  }
  // BVH of static shapes, nearest child first.
  const Accel& a = *accel_;
  if (!a.nodes.empty()) {
    const Eigen::Vector3d inv_d = dir_unit.cwiseInverse();
    int stack[64];
    int top = 0;
    if (slab_entry(a.nodes[0].lo, a.nodes[0].hi, origin, inv_d, best_s) < kInf) stack[top++] = 0;
    while (top > 0) {
      const int ni = stack[--top];
      const Accel::Node& node = a.nodes[ni];
      if (node.count > 0) {
        for (int i = node.start; i < node.start + node.count; ++i) {
          const int id = a.order[i];
          if (intersect_shape(shapes_[id], origin, dir_unit, best_s, &s, &n)) {
            best_s = s;
            best_id = id;
            best_n = n;
            best_refl = shapes_[id].reflectivity;
          }
        }
        continue;
      }
      const int l = ni + 1, r = node.start;
      const double tl = slab_entry(a.nodes[l].lo, a.nodes[l].hi, origin, inv_d, best_s);
      const double tr = slab_entry(a.nodes[r].lo, a.nodes[r].hi, origin, inv_d, best_s);
      // Push the farther first so the nearer is popped first.
      if (tl <= tr) {
        if (tr < kInf) stack[top++] = r;
        if (tl < kInf) stack[top++] = l;
      } else {
        if (tl < kInf) stack[top++] = l;
        if (tr < kInf) stack[top++] = r;
      }
    }
  }

  for (std::size_t k = 0; k < placed_dynamics.size(); ++k) {
    const Shape& placed = placed_dynamics[k];
    const double radius = a.dynamics[k].radius;
    // Bounding-sphere cull before the exact test.
    const Eigen::Vector3d oc = placed.T_world_shape.translation() - origin;
    const double along = oc.dot(dir_unit);
    if (along < -radius || along > best_s + radius) continue;
    if ((oc - along * dir_unit).squaredNorm() > radius * radius) continue;
    if (intersect_shape(placed, origin, dir_unit, best_s, &s, &n)) {
      best_s = s;
      best_id = kDynamicIdBase + static_cast<int>(k);
      best_n = n;
      best_refl = placed.reflectivity;
    }
  }

  if (a.raycast_voxels(origin, dir_unit, best_s, &s, &n)) {
    best_s = s;
    best_id = kPointCloudId;
    best_n = n;
    best_refl = a.voxel_reflectivity;
  }

  if (best_id == std::numeric_limits<int>::min()) return false;
  if (hit) {
    hit->range_m = best_s;
    hit->p_world = origin + best_s * dir_unit;
    hit->normal_world = best_n;
    hit->reflectivity = best_refl;
    hit->object_id = best_id;
  }
  return true;
}

double World::distance(const Eigen::Vector3d& p_world, double t_s) const {
  double best = ground_distance(ground_, p_world);
  const Accel& a = *accel_;
  if (!a.nodes.empty()) {
    // Branch and bound over the BVH: box distance is a lower bound of the shapes inside.
    int stack[64];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Accel::Node& node = a.nodes[stack[--top]];
      if (box_distance_lb(node.lo, node.hi, p_world) >= best) continue;
      if (node.count > 0) {
        for (int i = node.start; i < node.start + node.count; ++i) {
          best = std::min(best, shape_distance(shapes_[a.order[i]], p_world));
        }
        continue;
      }
      const int ni = static_cast<int>(&node - a.nodes.data());
      stack[top++] = node.start;
      stack[top++] = ni + 1;
    }
  }
  for (std::size_t k = 0; k < a.dynamics.size(); ++k) {
    best = std::min(best, shape_distance(dynamic_shape_at(k, t_s), p_world));
  }
  best = std::min(best, a.voxel_distance(p_world));
  return best;
}

Eigen::Vector3d World::distance_gradient(const Eigen::Vector3d& p_world, double t_s) const {
  constexpr double h = 1e-5;
  Eigen::Vector3d g;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d e = Eigen::Vector3d::Zero();
    e[k] = h;
    g[k] = (distance(p_world + e, t_s) - distance(p_world - e, t_s)) / (2.0 * h);
  }
  return g;
}

double WorldDistanceField::distance(const Eigen::Vector3d& p_world,
                                    Eigen::Vector3d* gradient_world) const {
  if (gradient_world) *gradient_world = world_->distance_gradient(p_world, t_s_);
  return world_->distance(p_world, t_s_);
}

bool WorldDistanceField::contains(const Eigen::Vector3d& p_world) const {
  return world_->info().bounds.contains(p_world);
}

}  // namespace earol::sim
