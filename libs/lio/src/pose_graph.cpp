// The pose graph of relocalization, solved with Ceres. Ceres is used only in this file.
#include "earol/lio/pose_graph.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <memory>

#include "earol/core/error.hpp"

namespace earol::lio {

namespace {

// Parameter layout per node: translation [3], then the quaternion [4] in Eigen's storage
// order (x, y, z, w) under ceres::EigenQuaternionManifold.
struct EdgeResidual {
  EdgeResidual(const Eigen::Isometry3d& T_ab, const Mat6& sqrt_information_t)
      : t_ab(T_ab.translation()),
        q_ab(Eigen::Quaterniond(T_ab.linear()).normalized()),
        sqrt_info_t(sqrt_information_t) {}

  template <class T>
  bool operator()(const T* ta, const T* qa, const T* tb, const T* qb, T* out) const {
    using V3 = Eigen::Matrix<T, 3, 1>;
    using Q = Eigen::Quaternion<T>;
    const Eigen::Map<const V3> p_a(ta), p_b(tb);
    const Eigen::Map<const Q> q_a(qa), q_b(qb);
    const Q q_ab_m = q_ab.template cast<T>();
    // Translation error in the measured frame b: R_ab^T (R_a^T (t_b − t_a) − t_ab).
    const V3 dt = q_ab_m.conjugate() * (q_a.conjugate() * (p_b - p_a) - t_ab.template cast<T>());
    // Rotation error Log(R_ab^T R_a^T R_b), as an angle-axis vector.
    const Q q_err = q_ab_m.conjugate() * q_a.conjugate() * q_b;
    const T wxyz[4] = {q_err.w(), q_err.x(), q_err.y(), q_err.z()};
    T dtheta[3];
    ceres::QuaternionToAngleAxis(wxyz, dtheta);
    Eigen::Matrix<T, 6, 1> r;
    r << dt, V3(dtheta[0], dtheta[1], dtheta[2]);
    Eigen::Map<Eigen::Matrix<T, 6, 1>> residual(out);
    residual = sqrt_info_t.template cast<T>() * r;
    return true;
  }

  Vec3 t_ab;
  Eigen::Quaterniond q_ab;
  Mat6 sqrt_info_t;  ///< Lᵀ with information = L Lᵀ
};

}  // namespace

void PoseGraphConfig::validate() const {
  EAROL_CHECK(std::isfinite(loop_loss_scale),
              "pose_graph.loop_loss_scale must be finite, got " << loop_loss_scale);
  EAROL_CHECK(max_iterations >= 1,
              "pose_graph.max_iterations must be >= 1, got " << max_iterations);
  EAROL_CHECK(std::isfinite(function_tolerance) && function_tolerance > 0.0,
              "pose_graph.function_tolerance must be positive, got " << function_tolerance);
  EAROL_CHECK(fixed_node >= 0, "pose_graph.fixed_node must be >= 0, got " << fixed_node);
}

Vec6 pose_graph_residual(const Eigen::Isometry3d& T_world_a, const Eigen::Isometry3d& T_world_b,
                         const Eigen::Isometry3d& T_a_b_measured) {
  const EdgeResidual f(T_a_b_measured, Mat6::Identity());
  const Vec3 ta = T_world_a.translation(), tb = T_world_b.translation();
  const Eigen::Quaterniond qa(T_world_a.linear()), qb(T_world_b.linear());
  Vec6 r;
  f(ta.data(), qa.normalized().coeffs().data(), tb.data(), qb.normalized().coeffs().data(),
    r.data());
  return r;
}

PoseGraphResult optimize_pose_graph(const std::vector<Eigen::Isometry3d>& initial_T_world_node,
                                    const std::vector<PoseGraphEdge>& edges,
                                    const PoseGraphConfig& config) {
  config.validate();
  const int n = static_cast<int>(initial_T_world_node.size());
  EAROL_CHECK(n >= 1, "pose graph: no nodes");
  EAROL_CHECK(config.fixed_node < n, "pose_graph.fixed_node " << config.fixed_node
                                                              << " is not a node (" << n
                                                              << " nodes)");
  std::vector<double> t(3 * static_cast<std::size_t>(n)), q(4 * static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const Eigen::Isometry3d& T = initial_T_world_node[static_cast<std::size_t>(i)];
    EAROL_CHECK(T.matrix().allFinite(), "pose graph: node " << i << " has a non-finite pose");
    Eigen::Map<Vec3> t_i(&t[3 * i]);
    Eigen::Map<Eigen::Vector4d> q_i(&q[4 * i]);
    t_i = T.translation();
    q_i = Eigen::Quaterniond(T.linear()).normalized().coeffs();
  }

  ceres::Problem problem;
  for (std::size_t k = 0; k < edges.size(); ++k) {
    const PoseGraphEdge& e = edges[k];
    EAROL_CHECK(
        e.from >= 0 && e.from < n && e.to >= 0 && e.to < n && e.from != e.to,
        "pose graph: edge " << k << " joins nodes " << e.from << " and " << e.to << " of " << n);
    EAROL_CHECK(e.T_from_to.matrix().allFinite() && e.information.allFinite(),
                "pose graph: edge " << k << " is not finite");
    const Eigen::LLT<Mat6> llt(0.5 * (e.information + e.information.transpose()));
    EAROL_CHECK(
        llt.info() == Eigen::Success,
        "pose graph: edge " << k << " has an information matrix that is not positive definite");
    const Mat6 sqrt_info_t = llt.matrixL().transpose();
    auto* cost = new ceres::AutoDiffCostFunction<EdgeResidual, 6, 3, 4, 3, 4>(
        new EdgeResidual(e.T_from_to, sqrt_info_t));
    ceres::LossFunction* loss = e.loop_closure && config.loop_loss_scale > 0.0
                                    ? new ceres::CauchyLoss(config.loop_loss_scale)
                                    : nullptr;
    problem.AddResidualBlock(cost, loss, &t[3 * e.from], &q[4 * e.from], &t[3 * e.to],
                             &q[4 * e.to]);
  }
  PoseGraphResult result;
  result.T_world_node = initial_T_world_node;
  if (edges.empty()) {
    result.converged = true;
    return result;
  }
  for (int i = 0; i < n; ++i) {
    if (!problem.HasParameterBlock(&q[4 * i])) continue;
    problem.SetManifold(&q[4 * i], new ceres::EigenQuaternionManifold);
  }
  if (problem.HasParameterBlock(&t[3 * config.fixed_node])) {
    problem.SetParameterBlockConstant(&t[3 * config.fixed_node]);
    problem.SetParameterBlockConstant(&q[4 * config.fixed_node]);
  }

  ceres::Solver::Options options;
  options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  options.max_num_iterations = config.max_iterations;
  options.function_tolerance = config.function_tolerance;
  options.gradient_tolerance = 1e-14;
  options.parameter_tolerance = 1e-12;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);

  result.initial_cost = summary.initial_cost;
  result.final_cost = summary.final_cost;
  result.iterations = static_cast<int>(summary.iterations.size());
  result.converged = summary.termination_type == ceres::CONVERGENCE;
  if (!summary.IsSolutionUsable()) return result;
  for (int i = 0; i < n; ++i) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Map<const Vec3>(&t[3 * i]);
    T.linear() = Eigen::Quaterniond(Eigen::Map<const Eigen::Vector4d>(&q[4 * i]))
                     .normalized()
                     .toRotationMatrix();
    result.T_world_node[static_cast<std::size_t>(i)] = T;
  }
  return result;
}

}  // namespace earol::lio
