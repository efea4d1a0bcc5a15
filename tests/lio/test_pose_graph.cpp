// Pose graph over keyframes (issue 21), solved with Ceres: a square loop whose odometry drifts,
// closed by one loop edge, against the closed form (the loop's discrepancy spread evenly over
// its edges) and against a dense least-squares solve of the same linear problem; a wrong loop
// edge under the robust loss against the same edge without it; bad input refused by name.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "earol/core/so3.hpp"
#include "earol/lio/pose_graph.hpp"

namespace earol::lio {
namespace {

// A 4 m square flown in 1 m steps, turning 90° left at each corner: 16 nodes, node 16 = node 0.
std::vector<Eigen::Isometry3d> square_truth() {
  std::vector<Eigen::Isometry3d> T;
  Eigen::Isometry3d cur = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 16; ++i) {
    T.push_back(cur);
    Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
    step.translation() = Vec3(1.0, 0.0, 0.0);
    if (i % 4 == 3) step.linear() = so3::rot_z(kPi / 2);
    cur = cur * step;
  }
  return T;
}

Mat6 info(double w_t, double w_r) {
  Mat6 m = Mat6::Zero();
  m.topLeftCorner<3, 3>() = Mat3::Identity() * w_t;
  m.bottomRightCorner<3, 3>() = Mat3::Identity() * w_r;
  return m;
}

struct Drifting {
  std::vector<Eigen::Isometry3d> truth, dead_reckoning;
  std::vector<PoseGraphEdge> edges;
  Vec3 drift = Vec3(0.05, 0.03, -0.01);  ///< per-step translation bias, in the step's frame
};

Drifting drifting_square() {
  Drifting d;
  d.truth = square_truth();
  const int n = static_cast<int>(d.truth.size());
  d.dead_reckoning.push_back(d.truth[0]);
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    PoseGraphEdge e;
    e.from = i;
    e.to = j;
    e.T_from_to = d.truth[i].inverse() * d.truth[j];
    e.T_from_to.translation() += d.drift;
    e.information = info(1.0, 1e8);  // rotations exact: the problem is linear in translation
    if (j == 0) {
      e.T_from_to = d.truth[i].inverse() * d.truth[0];  // the loop closure: exact
      e.loop_closure = true;
    } else {
      d.dead_reckoning.push_back(d.dead_reckoning.back() * e.T_from_to);
    }
    d.edges.push_back(e);
  }
  return d;
}

TEST(PoseGraph, ResidualIsZeroAtTheMeasurement) {
  Eigen::Isometry3d a = Eigen::Isometry3d::Identity(), b = Eigen::Isometry3d::Identity();
  a.linear() = so3::exp(Vec3(0.1, -0.2, 0.3));
  a.translation() = Vec3(1, 2, 3);
  b.linear() = so3::exp(Vec3(-0.3, 0.1, 0.2));
  b.translation() = Vec3(-1, 0.5, 2);
  EXPECT_LT(pose_graph_residual(a, b, a.inverse() * b).norm(), 1e-12);
  // A measured rotation off by 0.01 rad about z shows up as that rotation vector.
  Eigen::Isometry3d m = a.inverse() * b;
  m.linear() = m.linear() * so3::rot_z(0.01);
  const Vec6 r = pose_graph_residual(a, b, m);
  EXPECT_NEAR(r.head<3>().norm(), 0.0, 1e-12);
  EXPECT_NEAR((r.tail<3>() - Vec3(0, 0, -0.01)).norm(), 0.0, 1e-12);
}

TEST(PoseGraph, SquareLoopMatchesClosedFormAndDenseSolve) {
  const Drifting d = drifting_square();
  const int n = static_cast<int>(d.truth.size());
  PoseGraphConfig cfg;
  cfg.loop_loss_scale = 0.0;  // plain least squares: the closed form applies
  const PoseGraphResult r = optimize_pose_graph(d.dead_reckoning, d.edges, cfg);
  ASSERT_TRUE(r.converged);
  ASSERT_EQ(static_cast<int>(r.T_world_node.size()), n);
  EXPECT_LT(r.final_cost, r.initial_cost);

  // Closed form: with exact rotations every edge's world-frame translation is its measurement
  // plus the same correction −e/(edges), e the loop's discrepancy.
  Vec3 e = Vec3::Zero();
  std::vector<Vec3> step_world(n);
  for (int i = 0; i < n; ++i) {
    step_world[i] = d.truth[i].linear() * d.edges[i].T_from_to.translation();
    e += step_world[i];
  }
  Vec3 p = d.truth[0].translation();
  for (int i = 1; i < n; ++i) {
    p += step_world[i - 1] - e / n;
    EXPECT_LT((r.T_world_node[i].translation() - p).norm(), 1e-5) << "node " << i;
    EXPECT_LT(so3::log(r.T_world_node[i].linear().transpose() * d.truth[i].linear()).norm(), 1e-5);
  }

  // Dense least squares of the same linear problem in the translations of nodes 1…n−1.
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3 * n, 3 * (n - 1));
  Eigen::VectorXd b = Eigen::VectorXd::Zero(3 * n);
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    // t_j − t_i = step_world[i]
    if (j > 0) A.block<3, 3>(3 * i, 3 * (j - 1)) += Mat3::Identity();
    if (i > 0) A.block<3, 3>(3 * i, 3 * (i - 1)) -= Mat3::Identity();
    b.segment<3>(3 * i) = step_world[i];
    if (j == 0) b.segment<3>(3 * i) -= d.truth[0].translation();
    if (i == 0) b.segment<3>(3 * i) += d.truth[0].translation();
  }
  const Eigen::VectorXd x = A.colPivHouseholderQr().solve(b);
  for (int i = 1; i < n; ++i) {
    EXPECT_LT((r.T_world_node[i].translation() - x.segment<3>(3 * (i - 1))).norm(), 1e-5) << i;
  }
  // The loop closes: dead reckoning misses the start by the accumulated drift; the graph's
  // poses are nearer the truth than dead reckoning's at the worst node.
  const Eigen::Isometry3d end_dr = d.dead_reckoning.back() * d.edges.back().T_from_to;
  EXPECT_GT((end_dr.translation() - d.truth[0].translation()).norm(), 0.1);
  double worst_dr = 0.0, worst_graph = 0.0;
  for (int i = 0; i < n; ++i) {
    worst_dr =
        std::max(worst_dr, (d.dead_reckoning[i].translation() - d.truth[i].translation()).norm());
    worst_graph =
        std::max(worst_graph, (r.T_world_node[i].translation() - d.truth[i].translation()).norm());
  }
  EXPECT_LT(worst_graph, worst_dr);
}

TEST(PoseGraph, RobustLossBoundsAWrongLoopClosure) {
  Drifting d = drifting_square();
  // A wrong closure: node 8 (across the square) claimed 1 m from node 0.
  PoseGraphEdge wrong;
  wrong.from = 8;
  wrong.to = 0;
  wrong.T_from_to.translation() = Vec3(1.0, 0.0, 0.0);
  wrong.information = info(1.0, 1.0);
  wrong.loop_closure = true;
  const PoseGraphResult clean = optimize_pose_graph(d.dead_reckoning, d.edges, {});
  d.edges.push_back(wrong);
  PoseGraphConfig plain;
  plain.loop_loss_scale = 0.0;
  const PoseGraphResult robust = optimize_pose_graph(d.dead_reckoning, d.edges, {});
  const PoseGraphResult pulled = optimize_pose_graph(d.dead_reckoning, d.edges, plain);
  const auto max_dev = [&](const PoseGraphResult& r) {
    double m = 0.0;
    for (std::size_t i = 0; i < d.truth.size(); ++i)
      m = std::max(m,
                   (r.T_world_node[i].translation() - clean.T_world_node[i].translation()).norm());
    return m;
  };
  EXPECT_LT(max_dev(robust), 0.5 * max_dev(pulled));
  EXPECT_GT(max_dev(pulled), 0.5);
}

TEST(PoseGraph, BadInputIsRefused) {
  const Drifting d = drifting_square();
  std::vector<PoseGraphEdge> edges = d.edges;
  edges[3].to = 99;
  EXPECT_THROW(optimize_pose_graph(d.dead_reckoning, edges, {}), Error);
  edges = d.edges;
  edges[2].information(0, 0) = -1.0;
  EXPECT_THROW(optimize_pose_graph(d.dead_reckoning, edges, {}), Error);
  EXPECT_THROW(optimize_pose_graph({}, {}, {}), Error);
  PoseGraphConfig cfg;
  cfg.fixed_node = 100;
  EXPECT_THROW(optimize_pose_graph(d.dead_reckoning, d.edges, cfg), Error);
}

}  // namespace
}  // namespace earol::lio
