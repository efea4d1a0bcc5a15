// "No allocation in the loop": count heap allocations made by warm-started NMPC and
// geometric calls (global operator new replaced in this test executable only).
#include <gtest/gtest.h>

#include <vector>

#include "common/allocation_counter.hpp"
#include "earol/nmpc/geometric_controller.hpp"
#include "earol/nmpc/nmpc_controller.hpp"
#include "earol/nmpc/reference_trajectories.hpp"

namespace earol::nmpc {
namespace {

TEST(NoAllocation, ControlCallsDoNotTouchTheHeap) {
  {
    // The counter sees allocations at all (the replacement is active).
    const long before = earol::test::allocation_count();
    std::vector<int> v(10);
    EXPECT_GT(earol::test::allocation_count(), before);
  }
  Config cfg;
  PlatformParams pf;
  NmpcController nmpc(cfg, pf);
  GeometricController geo(cfg, pf);
  FigureEight f8;
  const Trajectory traj = f8.trajectory();
  const YawProfile yaw = constant_yaw(0.1);
  for (Controller* ctl : {static_cast<Controller*>(&nmpc), static_cast<Controller*>(&geo)}) {
    OdometryState s;
    s.health = OdometryHealth::kOk;
    const ReferencePoint r0 = sample_reference(traj, yaw, 0.0);
    s.T_world_body.translation() = r0.p_world + Eigen::Vector3d(0.1, 0, 0);
    s.v_world = r0.v_world;
    ctl->track(s, traj, yaw);  // first call may set things up
    const long before = earol::test::allocation_count();
    for (int k = 1; k <= 50; ++k) {
      s.stamp_s = 0.02 * k;
      const SolveResult r = ctl->track(s, traj, yaw);
      ASSERT_TRUE(std::isfinite(r.command.thrust_n));
    }
    EXPECT_EQ(earol::test::allocation_count() - before, 0) << ctl->name();
  }
}

}  // namespace
}  // namespace earol::nmpc
