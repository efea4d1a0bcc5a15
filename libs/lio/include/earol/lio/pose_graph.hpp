#pragma once
/// \file
/// Pose graph over keyframes (EAROL section IV, "Relocalization Module": "pose graph
/// optimization"; issue 21): nodes are keyframe poses T_world_node, edges relative-pose
/// measurements T_from_to from the odometry (consecutive keyframes) and from verified loop
/// closures (relocalization against an earlier keyframe), the latter under a robust loss so
/// that one wrong closure cannot bend the whole graph. Solved by Ceres (sparse Cholesky,
/// Levenberg–Marquardt); Ceres stays inside the .cpp, this header needs Eigen only.
///
/// The residual of an edge (a, b) with measurement T_ab = (R_ab, t_ab) is the 6-vector
///   r = [R_ab^T (R_a^T (t_b − t_a) − t_ab); Log(R_ab^T R_a^T R_b)]
/// (translation error expressed in the measured frame b, rotation error as a rotation
/// vector), whitened by the square root of the edge's 6 × 6 information. It is zero when the
/// poses agree with the measurement exactly.

#include <Eigen/Geometry>
#include <vector>

#include "earol/lio/nav_state.hpp"
#include "earol/lio/point_to_plane.hpp"

namespace earol::lio {

/// One relative-pose measurement between two nodes.
struct PoseGraphEdge {
  int from = 0;
  int to = 0;
  Eigen::Isometry3d T_from_to = Eigen::Isometry3d::Identity();
  Mat6 information = Mat6::Identity();  ///< of [δt; δθ] (translation first) [1/m², 1/rad²]
  bool loop_closure = false;            ///< robust loss (PoseGraphConfig::loop_loss_scale)
};

/// Parameters of the pose-graph solve.
struct PoseGraphConfig {
  /// Cauchy loss scale on the whitened squared residual of loop-closure edges (a loop edge
  /// whose whitened error is far beyond this scale pulls with a bounded force); ≤ 0 = none.
  double loop_loss_scale = 1.0;
  int max_iterations = 100;
  double function_tolerance = 1e-12;
  int fixed_node = 0;  ///< this node keeps its initial pose (gauge freedom)

  /// Throws earol::Error naming the offending field.
  void validate() const;
};

struct PoseGraphResult {
  std::vector<Eigen::Isometry3d> T_world_node;  ///< optimised poses (initial ones on failure)
  bool converged = false;
  int iterations = 0;
  double initial_cost = 0.0;  ///< ½ Σ ρ(‖r‖²) at the initial poses
  double final_cost = 0.0;
};

/// The residual of one edge at the given poses (unwhitened), as the solver uses it.
Vec6 pose_graph_residual(const Eigen::Isometry3d& T_world_a, const Eigen::Isometry3d& T_world_b,
                         const Eigen::Isometry3d& T_a_b_measured);

/// Optimises the node poses. Throws earol::Error for an edge naming a missing node, a
/// non-positive-definite information matrix, non-finite poses, or an invalid config.
PoseGraphResult optimize_pose_graph(const std::vector<Eigen::Isometry3d>& initial_T_world_node,
                                    const std::vector<PoseGraphEdge>& edges,
                                    const PoseGraphConfig& config = {});

}  // namespace earol::lio
