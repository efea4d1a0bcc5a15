// Walkthrough: the core vocabulary types. Builds a rest-to-rest Trajectory, samples it, and
// shows where the tilted MID360 looks from the body frame.
#include <cstdio>

#include "earol/core/core.hpp"

int main() {
  using namespace earol;
  // A 4 m hop at 1 m altitude in 3 s, quintic so that it starts and ends at rest.
  const Trajectory traj =
      Trajectory::rest_to_rest(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(4, 0, 1), 3.0);
  for (double t = 0.0; t <= traj.duration() + 1e-9; t += 0.5) {
    const Eigen::Vector3d p = traj.position(t), v = traj.velocity(t);
    std::printf("t=%.1f s  p=(%.2f, %.2f, %.2f) m  |v|=%.2f m/s\n", t, p.x(), p.y(), p.z(), v.norm());
  }
  // The paper's mount: sensor x axis pitched up 20° after turning the housing upside-down.
  const LidarParams lidar;
  const Eigen::Vector3d forward_in_lidar = lidar.R_body_lidar().transpose() * Eigen::Vector3d::UnitX();
  std::printf("body forward seen from the tilted MID360: (%.3f, %.3f, %.3f)\n", forward_in_lidar.x(),
              forward_in_lidar.y(), forward_in_lidar.z());
  return 0;
}
