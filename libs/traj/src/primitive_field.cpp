#include "earol/traj/primitive_field.hpp"

#include <cmath>
#include <limits>
#include <random>

#include "earol/core/error.hpp"

namespace earol::traj {
namespace {

// Signed distance to a box centred at the origin with half extents h (the standard
// exterior / interior split), with its gradient.
double centred_box_distance(const Eigen::Vector3d& q, const Eigen::Vector3d& h,
                            Eigen::Vector3d* grad) {
  const Eigen::Vector3d a = q.cwiseAbs() - h;
  const Eigen::Vector3d outside = a.cwiseMax(0.0);
  const double out_norm = outside.norm();
  if (out_norm > 0.0) {
    if (grad) {
      *grad = outside / out_norm;
      for (int k = 0; k < 3; ++k) (*grad)(k) *= (q(k) < 0.0 ? -1.0 : 1.0);
    }
    return out_norm;
  }
  // Inside: distance to the nearest face (negative).
  int axis = 0;
  a.maxCoeff(&axis);
  if (grad) {
    grad->setZero();
    (*grad)(axis) = q(axis) < 0.0 ? -1.0 : 1.0;
  }
  return a(axis);
}

}  // namespace

double box_distance(const Box& b, const Eigen::Vector3d& p, Eigen::Vector3d* grad) {
  const Eigen::Vector3d c = 0.5 * (b.min_corner + b.max_corner);
  const Eigen::Vector3d h = 0.5 * (b.max_corner - b.min_corner);
  return centred_box_distance(p - c, h, grad);
}

double cylinder_distance(const Cylinder& c, const Eigen::Vector3d& p, Eigen::Vector3d* grad) {
  // A finite cylinder is a "box" in (radial, axial) coordinates.
  const Eigen::Vector2d dxy = p.head<2>() - c.center_xy;
  const double r = dxy.norm();
  const double zc = 0.5 * (c.z_min + c.z_max);
  const double hz = 0.5 * (c.z_max - c.z_min);
  const double dr = r - c.radius_m;
  const double dz = std::abs(p.z() - zc) - hz;
  const double zsign = p.z() < zc ? -1.0 : 1.0;
  const Eigen::Vector2d radial = r > 1e-12 ? Eigen::Vector2d(dxy / r) : Eigen::Vector2d(1.0, 0.0);
  double d = 0.0;
  if (dr > 0.0 || dz > 0.0) {
    const double a = std::max(dr, 0.0), b = std::max(dz, 0.0);
    d = b == 0.0 ? a : (a == 0.0 ? b : std::sqrt(a * a + b * b));
    if (grad) {
      grad->head<2>() = radial * (a / d);
      grad->z() = zsign * b / d;
    }
  } else if (dr > dz) {
    d = dr;
    if (grad) *grad << radial, 0.0;
  } else {
    d = dz;
    if (grad) *grad << 0.0, 0.0, zsign;
  }
  return d;
}

PrimitiveField::PrimitiveField(const Eigen::Vector3d& bounds_min,
                               const Eigen::Vector3d& bounds_max)
    : bounds_min_(bounds_min), bounds_max_(bounds_max) {
  EAROL_CHECK(bounds_min.allFinite() && bounds_max.allFinite() &&
                  (bounds_max - bounds_min).minCoeff() > 0.0,
              "PrimitiveField: bounds must be finite with max > min");
}

bool PrimitiveField::contains(const Eigen::Vector3d& p) const {
  return (p - bounds_min_).minCoeff() >= 0.0 && (bounds_max_ - p).minCoeff() >= 0.0;
}

double PrimitiveField::distance(const Eigen::Vector3d& p, Eigen::Vector3d* grad) const {
  // Find the nearest primitive by value only, then take the gradient of that one.
  double best = std::numeric_limits<double>::infinity();
  int best_cylinder = -1, best_box = -1;
  for (std::size_t k = 0; k < cylinders_.size(); ++k) {
    const Cylinder& c = cylinders_[k];
    const double r = (p.head<2>() - c.center_xy).norm();
    // Lower bound from the radial gap alone: skip the exact (finite-height) distance when it
    // cannot win.
    if (r - c.radius_m >= best) continue;
    const double d = cylinder_distance(c, p, nullptr);
    if (d < best) {
      best = d;
      best_cylinder = static_cast<int>(k);
    }
  }
  for (std::size_t k = 0; k < boxes_.size(); ++k) {
    const double d = box_distance(boxes_[k], p, nullptr);
    if (d < best) {
      best = d;
      best_box = static_cast<int>(k);
      best_cylinder = -1;
    }
  }
  if (grad) {
    grad->setZero();
    if (best_box >= 0) {
      box_distance(boxes_[best_box], p, grad);
    } else if (best_cylinder >= 0) {
      cylinder_distance(cylinders_[best_cylinder], p, grad);
    }
  }
  return best;
}

PrimitiveField PrimitiveField::random_forest(unsigned seed, const ForestSpec& spec) {
  EAROL_CHECK(spec.count >= 0 && spec.radius_min_m > 0.0 && spec.radius_max_m >= spec.radius_min_m,
              "PrimitiveField::random_forest: bad count or radii");
  EAROL_CHECK((spec.centers_max - spec.centers_min).minCoeff() > 0.0,
              "PrimitiveField::random_forest: empty centre rectangle");
  PrimitiveField field(spec.bounds_min, spec.bounds_max);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(spec.centers_min.x(), spec.centers_max.x());
  std::uniform_real_distribution<double> uy(spec.centers_min.y(), spec.centers_max.y());
  std::uniform_real_distribution<double> ur(spec.radius_min_m, spec.radius_max_m);
  int placed = 0;
  for (int attempt = 0; placed < spec.count && attempt < 100 * (spec.count + 1); ++attempt) {
    Cylinder c;
    c.center_xy = Eigen::Vector2d(ux(rng), uy(rng));
    c.radius_m = ur(rng);
    bool ok = true;
    for (const auto& p : spec.keep_free) {
      if ((p.head<2>() - c.center_xy).norm() < c.radius_m + spec.keep_free_m) ok = false;
    }
    if (!ok) continue;
    field.add(c);
    ++placed;
  }
  return field;
}

}  // namespace earol::traj
