// A receding-horizon step allocates nothing once the planner's buffers have grown
// (docs/design.md, code style 10).
// This executable replaces the global operator new to count allocations.
#include <gtest/gtest.h>

#include <vector>

#include "common/allocation_counter.hpp"
#include "earol/core/platform.hpp"
#include "earol/yaw/yaw_planner.hpp"

namespace {

class Ripple final : public earol::yaw::SectorEntropySource {
 public:
  double sector_entropy(const Eigen::Vector3d& p, double yaw) const override {
    return 0.5 + 0.5 * std::sin(3.0 * yaw + p.x());
  }
  double max_sector_entropy() const override { return 1.0; }
};

TEST(NoAllocation, TheCounterSeesAllocations) {
  const long before = earol::test::allocation_count();
  auto* v = new std::vector<int>(100);
  EXPECT_GE(earol::test::allocation_count() - before, 2);  // the vector and its storage
  delete v;
}

TEST(NoAllocation, SteadyStatePlanningDoesNotAllocate) {
  for (const auto mode :
       {earol::yaw::YawMode::kPerceptionAware, earol::yaw::YawMode::kDifferential}) {
    for (const auto search :
         {earol::yaw::SearchAlgorithm::kDijkstra, earol::yaw::SearchAlgorithm::kLayeredDp}) {
      earol::yaw::Config cfg;
      cfg.mode = mode;
      cfg.search = search;
      earol::yaw::YawPlanner planner(cfg);
      const earol::Trajectory traj =
          earol::Trajectory::rest_to_rest(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(4, 2, 1), 5.0);
      earol::TargetEstimate target;
      target.p_world = Eigen::Vector3d(3, -2, 0.5);
      target.v_world = Eigen::Vector3d(0.3, 0.4, 0);
      target.tracked = true;
      target.confidence = 0.8;
      const Ripple entropy;
      const earol::yaw::MountVisibility vis{earol::LidarParams{}};
      earol::yaw::YawRequest req;
      req.trajectory = &traj;
      req.target = &target;
      req.entropy = &entropy;
      req.visibility = &vis;  // FOV tracking and the view constraint allocate nothing either
      earol::yaw::YawPlan plan;
      planner.plan(req, plan);  // grows the buffers
      ASSERT_EQ(plan.status, earol::yaw::YawPlan::Status::kOk);
      const long before = earol::test::allocation_count();
      for (int step = 1; step <= 20; ++step) {
        req.t_now_s = 0.1 * step;
        req.yaw_rad = plan.sample(req.t_now_s).yaw_rad;
        req.yaw_rate_rads = plan.sample(req.t_now_s).yaw_rate_rads;
        planner.plan(req, plan);
      }
      EXPECT_EQ(earol::test::allocation_count() - before, 0) << earol::yaw::to_string(mode);
      EXPECT_EQ(plan.status, earol::yaw::YawPlan::Status::kOk);
    }
  }
}

}  // namespace
