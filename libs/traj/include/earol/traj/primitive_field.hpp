#pragma once
/// \file
/// `PrimitiveField`: an exact signed distance field of analytic obstacles (vertical cylinders
/// and axis-aligned boxes), implementing core's `DistanceField`. It gives the optimizer and
/// the benchmarks a ground truth with exact distance and gradient, independent of any map.

#include <Eigen/Core>
#include <vector>

#include "earol/core/distance_field.hpp"

namespace earol::traj {

/// Vertical cylinder: axis through (x, y), spanning z ∈ [z_min, z_max].
struct Cylinder {
  Eigen::Vector2d center_xy = Eigen::Vector2d::Zero();
  double radius_m = 0.5;
  double z_min = -1e9;
  double z_max = 1e9;
};

/// Axis-aligned box.
struct Box {
  Eigen::Vector3d min_corner = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_corner = Eigen::Vector3d::Ones();
};

class PrimitiveField : public DistanceField {
 public:
  PrimitiveField() = default;
  /// The field answers inside [bounds_min, bounds_max] (contains()); distance() works anywhere.
  PrimitiveField(const Eigen::Vector3d& bounds_min, const Eigen::Vector3d& bounds_max);

  void add(const Cylinder& c) { cylinders_.push_back(c); }
  void add(const Box& b) { boxes_.push_back(b); }
  const std::vector<Cylinder>& cylinders() const { return cylinders_; }
  const std::vector<Box>& boxes() const { return boxes_; }
  const Eigen::Vector3d& bounds_min() const { return bounds_min_; }
  const Eigen::Vector3d& bounds_max() const { return bounds_max_; }

  /// Signed Euclidean distance to the union of the primitives (negative inside), with its
  /// gradient (the gradient of the nearest primitive; +∞ distance and zero gradient if none).
  double distance(const Eigen::Vector3d& p_world,
                  Eigen::Vector3d* gradient_world = nullptr) const override;
  bool contains(const Eigen::Vector3d& p_world) const override;

  /// A seeded random forest: `count` vertical cylinders (unbounded in z) with radii in
  /// [radius_min_m, radius_max_m] and centres in the x–y rectangle [centers_min, centers_max],
  /// none within keep_free_m (plus its radius) of a `keep_free` point. The field answers on
  /// [bounds_min, bounds_max].
  struct ForestSpec {
    int count = 20;
    Eigen::Vector2d centers_min = Eigen::Vector2d(0, -4);
    Eigen::Vector2d centers_max = Eigen::Vector2d(16, 4);
    double radius_min_m = 0.25;
    double radius_max_m = 0.5;
    std::vector<Eigen::Vector3d> keep_free;
    double keep_free_m = 1.0;
    Eigen::Vector3d bounds_min = Eigen::Vector3d(-2, -6, 0);
    Eigen::Vector3d bounds_max = Eigen::Vector3d(20, 6, 3);
  };
  static PrimitiveField random_forest(unsigned seed, const ForestSpec& spec);

 private:
  Eigen::Vector3d bounds_min_ = Eigen::Vector3d::Constant(-1e9);
  Eigen::Vector3d bounds_max_ = Eigen::Vector3d::Constant(1e9);
  std::vector<Cylinder> cylinders_;
  std::vector<Box> boxes_;
};

/// Signed distance to one box and to one cylinder (exact), with gradients.
double box_distance(const Box& b, const Eigen::Vector3d& p, Eigen::Vector3d* grad);
double cylinder_distance(const Cylinder& c, const Eigen::Vector3d& p, Eigen::Vector3d* grad);

}  // namespace earol::traj
