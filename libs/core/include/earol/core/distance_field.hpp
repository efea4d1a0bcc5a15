#pragma once
/// \file
/// `DistanceField`: the interface the trajectory optimizer's obstacle penalty reads.

#include <Eigen/Core>

namespace earol {

class DistanceField {
 public:
  virtual ~DistanceField() = default;

  /// Distance to the nearest obstacle at p_world [m] (negative inside an obstacle where the
  /// implementation is signed). When gradient_world is non-null it receives ∂distance/∂p.
  virtual double distance(const Eigen::Vector3d& p_world,
                          Eigen::Vector3d* gradient_world = nullptr) const = 0;

  /// Whether p_world lies where the field has information.
  virtual bool contains(const Eigen::Vector3d& p_world) const = 0;
};

}  // namespace earol
