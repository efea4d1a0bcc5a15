#include "earol/yaw/yaw_planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "earol/core/error.hpp"
#include "earol/yaw/angles.hpp"

namespace earol::yaw {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kWeightSumTolerance = 1e-6;
/// The C¹ output's rate peaks at 1.5× the layer secant (yaw_spline.hpp).
constexpr double kSecantRateFraction = 2.0 / 3.0;

bool finite3(const Eigen::Vector3d& v) { return v.allFinite(); }
}  // namespace

const char* to_string(YawMode mode) {
  switch (mode) {
    case YawMode::kPerceptionAware:
      return "earol";
    case YawMode::kDifferential:
      return "differential";
    case YawMode::kFaceTarget:
      return "face_target";
  }
  return "?";
}

YawMode yaw_mode_from_string(const std::string& name) {
  if (name == "earol" || name == "perception_aware") return YawMode::kPerceptionAware;
  if (name == "differential") return YawMode::kDifferential;
  if (name == "face_target") return YawMode::kFaceTarget;
  throw Error("unknown yaw mode '" + name + "' (expected earol, differential or face_target)");
}

const char* to_string(YawPlan::Status status) {
  switch (status) {
    case YawPlan::Status::kOk:
      return "ok";
    case YawPlan::Status::kFallbackViewSoft:
      return "fallback_view_soft";
    case YawPlan::Status::kFallbackUnpruned:
      return "fallback_unpruned";
    case YawPlan::Status::kFallbackHold:
      return "fallback_hold";
    case YawPlan::Status::kInvalidInput:
      return "invalid_input";
  }
  return "?";
}

// ---------------------------------------------------------------------------------- Config

int Config::yaw_count() const {
  if (!(yaw_resolution_deg > 0.0) || !std::isfinite(yaw_resolution_deg)) return 0;
  return static_cast<int>(std::lround(360.0 / yaw_resolution_deg));
}

double Config::max_step_rad() const { return kSecantRateFraction * max_yaw_rate_rads * layer_dt_s; }

std::string Config::problem() const {
  std::ostringstream out;
  if (layers < 1 || layers > 10000) {
    out << "yaw.layers must be in [1, 10000], got " << layers;
  } else if (!(layer_dt_s > 0.0) || !std::isfinite(layer_dt_s)) {
    out << "yaw.layer_dt_s must be positive, got " << layer_dt_s;
  } else if (yaw_count() < 4 || yaw_count() > 36000) {
    out << "yaw.yaw_resolution_deg must give 4 … 36000 yaws per layer, got " << yaw_resolution_deg
        << " deg";
  } else if (!(max_yaw_rate_rads > 0.0) || !std::isfinite(max_yaw_rate_rads)) {
    out << "yaw.max_yaw_rate_rads must be positive, got " << max_yaw_rate_rads;
  } else if (!(alpha >= 0.0 && beta >= 0.0 && gamma >= 0.0)) {
    out << "yaw weights alpha, beta, gamma must be >= 0 and finite, got " << alpha << ", " << beta
        << ", " << gamma;
  } else if (!(std::abs(alpha + beta + gamma - 1.0) <= kWeightSumTolerance)) {
    out << "yaw weights must satisfy alpha + beta + gamma = 1 (EAROL Eq. cost), got " << alpha
        << " + " << beta << " + " << gamma << " = " << (alpha + beta + gamma);
  } else if (!(dead_zone_deg >= 0.0 && dead_zone_deg < 180.0)) {
    out << "yaw.dead_zone_deg must be in [0, 180), got " << dead_zone_deg;
  } else if (!(max_target_age_s >= 0.0)) {
    out << "yaw.max_target_age_s must be >= 0, got " << max_target_age_s;
  } else if (!(min_speed_mps >= 0.0) || !std::isfinite(min_speed_mps)) {
    out << "yaw.min_speed_mps must be >= 0, got " << min_speed_mps;
  } else if (!(view_lookahead_s > 0.0) || !std::isfinite(view_lookahead_s)) {
    out << "yaw.view_lookahead_s must be positive, got " << view_lookahead_s;
  } else if (!std::isfinite(view_ground_z_m)) {
    out << "yaw.view_ground_z_m must be finite, got " << view_ground_z_m;
  } else if (view_samples < 1 || view_samples > 100) {
    out << "yaw.view_samples must be in [1, 100], got " << view_samples;
  } else if (view_required_samples < 0 || view_required_samples > view_samples) {
    out << "yaw.view_required_samples must be in [0, view_samples = " << view_samples << "], got "
        << view_required_samples;
  } else if (fov_azimuth_bins < 36 || fov_azimuth_bins > 3600) {
    out << "yaw.fov_azimuth_bins must be in [36, 3600], got " << fov_azimuth_bins;
  } else if (!(fov_elevation_bin_deg > 0.0 && fov_elevation_bin_deg <= 10.0)) {
    out << "yaw.fov_elevation_bin_deg must be in (0, 10], got " << fov_elevation_bin_deg;
  } else if (!(fov_z_min_m < fov_z_max_m)) {
    out << "yaw.fov_z_min_m must be below yaw.fov_z_max_m, got " << fov_z_min_m << " and "
        << fov_z_max_m;
  } else if (max_step_rad() < 2.0 * kPi / yaw_count() - 1e-12) {
    out << "yaw: (2/3) * max_yaw_rate_rads * layer_dt_s = " << max_step_rad()
        << " rad is below the yaw resolution " << yaw_resolution_deg
        << " deg, so the yaw could never move; raise layer_dt_s or refine the resolution";
  }
  return out.str();
}

void Config::validate() const {
  const std::string p = problem();
  EAROL_CHECK(p.empty(), p);
}

// --------------------------------------------------------------------------- cost terms

double tracking_offset_rad(const Eigen::Vector3d& p_body_world, double yaw_rad,
                           const Eigen::Vector3d& p_target_world, double dead_zone_rad) {
  const Eigen::Vector3d d = p_target_world - p_body_world;
  // The offset relative to the FOV centre (the body forward axis) = atan2 in the body frame.
  const double offset = angle_diff(heading_of(d.x(), d.y()), yaw_rad);
  return std::abs(offset) <= dead_zone_rad ? 0.0 : offset;  // EAROL Eq. (T), dead zone ψ_th
}

double tracking_cost_fov(const Eigen::Vector3d& p_body_world, double yaw_rad,
                         const Eigen::Vector3d& p_target_world, double dead_zone_rad,
                         const MountVisibility* visibility) {
  // A yaw that does not see the target tracks nothing: cost it as maximally off (T = 1).
  if (visibility != nullptr && !visibility->is_visible(p_target_world - p_body_world, yaw_rad))
    return 1.0;
  return tracking_cost(tracking_offset_rad(p_body_world, yaw_rad, p_target_world, dead_zone_rad));
}

// --------------------------------------------------------------------------- YawPlanner

YawPlanner::YawPlanner(const Config& config) : config_(config), config_problem_(config.problem()) {}

std::string YawPlanner::set_weights(double alpha, double beta, double gamma) {
  Config c = config_;
  c.alpha = alpha;
  c.beta = beta;
  c.gamma = gamma;
  std::string p = c.problem();
  if (p.empty()) {
    config_ = c;
    config_problem_.clear();
  }
  return p;
}

YawPlan YawPlanner::plan(const YawRequest& request) {
  YawPlan out;
  plan(request, out);
  return out;
}

void YawPlanner::plan(const YawRequest& request, YawPlan& out) {
  out.message.clear();
  out.cost = 0.0;
  out.nodes_expanded = 0;
  out.edges_relaxed = 0;
  out.infeasible_nodes = 0;
  out.view_infeasible_nodes = 0;
  out.view_unconstrained_layers = 0;
  out.view_violations = 0;
  // Checked once per configuration; the request check builds a message only on failure, so
  // a valid step allocates nothing once the buffers have grown.
  if (!config_problem_.empty() || !request_ok(request)) {
    out.status = YawPlan::Status::kInvalidInput;
    out.message = config_problem_.empty() ? check_request(request) : config_problem_;
    hold(request, out);
    return;
  }
  out.status = YawPlan::Status::kOk;
  sample_layers(request, out);  // layers at equal time intervals along p(t)
  if (config_.mode == YawMode::kPerceptionAware) {
    build_graph(request, out);      // nodes (p, ψ, t), costs of EAROL Eq. (cost)
    view_constraint(request, out);  // the way ahead stays in view (Config::view_*)
    search(out);                    // Dijkstra with yaw-rate pruning, fallbacks
  } else {
    plan_baseline(request, out);
  }
  finish(request, out);  // smooth ψ(t), ψ̇(t) from the current yaw and rate
}

bool YawPlanner::request_ok(const YawRequest& r) {
  if (r.trajectory == nullptr || r.trajectory->empty()) return false;
  if (!std::isfinite(r.t_now_s) || !std::isfinite(r.yaw_rad) || !std::isfinite(r.yaw_rate_rads))
    return false;
  if (r.target != nullptr && r.target->tracked &&
      !(finite3(r.target->p_world) && finite3(r.target->v_world) &&
        std::isfinite(r.target->stamp_s)))
    return false;
  if (r.target != nullptr && r.target->tracked &&
      !(r.target->confidence >= 0.0 && r.target->confidence <= 1.0))
    return false;
  return true;
}

std::string YawPlanner::check_request(const YawRequest& r) const {
  std::ostringstream out;
  if (r.trajectory == nullptr || r.trajectory->empty()) {
    out << "yaw request: the trajectory is empty";
  } else if (!std::isfinite(r.t_now_s)) {
    out << "yaw request: t_now_s is not finite";
  } else if (!std::isfinite(r.yaw_rad) || !std::isfinite(r.yaw_rate_rads)) {
    out << "yaw request: current yaw " << r.yaw_rad << " rad or yaw rate " << r.yaw_rate_rads
        << " rad/s is not finite";
  } else if (r.target != nullptr && r.target->tracked &&
             !(finite3(r.target->p_world) && finite3(r.target->v_world) &&
               std::isfinite(r.target->stamp_s))) {
    out << "yaw request: the tracked target's position, velocity or stamp is not finite (p = "
        << r.target->p_world.transpose() << ", v = " << r.target->v_world.transpose() << ")";
  } else if (r.target != nullptr && r.target->tracked &&
             !(r.target->confidence >= 0.0 && r.target->confidence <= 1.0)) {
    out << "yaw request: the tracked target's confidence must be in [0, 1], got "
        << r.target->confidence;
  }
  return out.str();
}

void YawPlanner::hold(const YawRequest& r, YawPlan& out) {
  const int layers = std::clamp(config_.layers, 1, 10000);
  const double dt =
      config_.layer_dt_s > 0.0 && std::isfinite(config_.layer_dt_s) ? config_.layer_dt_s : 0.1;
  out.layer_times_s.clear();
  out.layer_yaws_rad.clear();
  if (!std::isfinite(r.yaw_rad) || !std::isfinite(r.t_now_s)) {
    out.spline = YawSpline{};  // nothing sensible to hold
    return;
  }
  knots_unwrapped_.assign(static_cast<std::size_t>(layers) + 1, r.yaw_rad);
  for (int k = 0; k <= layers; ++k) {
    out.layer_times_s.push_back(r.t_now_s + k * dt);
    out.layer_yaws_rad.push_back(wrap_angle(r.yaw_rad));
  }
  const double rate_limit = config_.max_yaw_rate_rads > 0.0 ? config_.max_yaw_rate_rads : 1.0;
  out.spline.build(r.t_now_s, dt, knots_unwrapped_, 0.0, rate_limit);
}

void YawPlanner::sample_layers(const YawRequest& r, YawPlan& out) {
  const int L = config_.layers;
  const double dt = config_.layer_dt_s;
  layer_p_world_.resize(static_cast<std::size_t>(L));
  layer_v_world_.resize(static_cast<std::size_t>(L));
  out.layer_times_s.resize(static_cast<std::size_t>(L) + 1);
  out.layer_times_s[0] = r.t_now_s;
  const double t_traj0 = r.t_now_s - r.trajectory->start_time_s();
  for (int k = 0; k < L; ++k) {
    const double t = (k + 1) * dt;
    out.layer_times_s[static_cast<std::size_t>(k) + 1] = r.t_now_s + t;
    layer_p_world_[static_cast<std::size_t>(k)] = r.trajectory->position(t_traj0 + t);
    layer_v_world_[static_cast<std::size_t>(k)] = r.trajectory->velocity(t_traj0 + t);
  }
  target_active_ = r.target != nullptr && r.target->tracked &&
                   r.t_now_s - r.target->stamp_s <= config_.max_target_age_s;
  beta_eff_ = target_active_ ? config_.beta * r.target->confidence : 0.0;
  visibility_ = r.visibility;
}

void YawPlanner::build_graph(const YawRequest& r, YawPlan& out) {
  const int L = config_.layers;
  const int N = config_.yaw_count();
  const double dyaw = 2.0 * kPi / N;
  graph_.resize(L, N);

  // Yaw nodes over [−π, π), shifted by a sub-cell offset so that the current yaw is a node:
  // holding the yaw is then exactly representable (E = 0), which the dead zone relies on.
  const double psi0 = wrap_angle(r.yaw_rad);
  double offset = std::fmod(psi0 + kPi, dyaw);
  if (offset < 0.0) offset += dyaw;
  grid_yaw_rad_.resize(static_cast<std::size_t>(N));
  for (int j = 0; j < N; ++j) grid_yaw_rad_[static_cast<std::size_t>(j)] = -kPi + offset + j * dyaw;
  graph_.anchor = static_cast<int>(std::lround((psi0 + kPi - offset) / dyaw)) % N;

  // Node costs α(1 − H̄) + βT (EAROL Eq. (cost), non-negative form of docs/paper-notes.md).
  const double alpha = config_.alpha, beta = beta_eff_;
  const double dead_zone = deg_to_rad(config_.dead_zone_deg);
  const bool use_entropy = r.entropy != nullptr && alpha > 0.0;
  const double h_max = use_entropy ? r.entropy->max_sector_entropy() : 0.0;
  const double inv_h_max = h_max > 0.0 && std::isfinite(h_max) ? 1.0 / h_max : 0.0;
  entropy_buffer_.resize(static_cast<std::size_t>(N));
  for (int k = 0; k < L; ++k) {
    const Eigen::Vector3d& p = layer_p_world_[static_cast<std::size_t>(k)];
    double* cost = graph_.node_cost.data() + static_cast<std::size_t>(k) * N;
    if (use_entropy && inv_h_max > 0.0) {
      // ΣH_i of the sector each yaw sees from this layer's position (EAROL Eq. (H_i)).
      r.entropy->sector_entropies(p, grid_yaw_rad_[0], dyaw, N, entropy_buffer_.data());
      for (int j = 0; j < N; ++j) {
        const double h = entropy_buffer_[static_cast<std::size_t>(j)];
        if (!std::isfinite(h)) {
          cost[j] = kInf;
          ++out.infeasible_nodes;
        } else {
          cost[j] = alpha * (1.0 - std::clamp(h * inv_h_max, 0.0, 1.0));
        }
      }
    } else {
      for (int j = 0; j < N; ++j) cost[j] = alpha;  // no information: H̄ = 0 everywhere
    }
    if (target_active_ && beta > 0.0) {
      // β_eff·T(ψ) from this layer's p(t) to the target predicted at the layer's time; T = 1
      // where the mount does not see the target (EAROL Eq. (T) through the FOV).
      const double t_layer = out.layer_times_s[static_cast<std::size_t>(k) + 1];
      const Eigen::Vector3d p_target = r.target->predict_position(t_layer);
      const Eigen::Vector3d d = p_target - p;
      const double bearing = heading_of(d.x(), d.y());
      for (int j = 0; j < N; ++j) {
        if (!(cost[j] < kInf)) continue;
        const double yaw = grid_yaw_rad_[static_cast<std::size_t>(j)];
        if (r.visibility != nullptr && !r.visibility->is_visible(d, yaw)) {
          cost[j] += beta;
          continue;
        }
        const double off = angle_diff(bearing, yaw);
        if (std::abs(off) > dead_zone) cost[j] += beta * tracking_cost(off);
      }
    }
  }

  // Edge costs γE (EAROL Eq. (E)) by circular index distance, and the yaw-rate pruning radius.
  for (int d = 0; d <= N / 2; ++d) {
    const double dpsi = d * dyaw;
    graph_.step_cost[static_cast<std::size_t>(d)] = config_.gamma * dpsi * dpsi;
  }
  const int pruned_step = static_cast<int>(std::floor(config_.max_step_rad() / dyaw + 1e-9));
  graph_.max_step = config_.prune ? pruned_step : N / 2;
}

void YawPlanner::view_constraint(const YawRequest& r, YawPlan& out) {
  const int L = config_.layers;
  const int N = config_.yaw_count();
  const int S = config_.view_samples;
  layer_view_active_.assign(static_cast<std::size_t>(L), 0);
  view_violates_.assign(static_cast<std::size_t>(L) * N, 0);
  view_points_rel_.resize(static_cast<std::size_t>(L) * S);
  if (visibility_ == nullptr || config_.view_required_samples == 0) return;
  const double t_traj0 = r.t_now_s - r.trajectory->start_time_s();
  for (int k = 0; k < L; ++k) {
    const Eigen::Vector3d& p = layer_p_world_[static_cast<std::size_t>(k)];
    const Eigen::Vector3d& v = layer_v_world_[static_cast<std::size_t>(k)];
    if (!(v.head<2>().norm() > config_.min_speed_mps)) continue;  // hovering: no way ahead
    // The look-ahead column: from the ground up to the flight altitude at q = p(t + t_ahead).
    const Eigen::Vector3d q =
        r.trajectory->position(t_traj0 + (k + 1) * config_.layer_dt_s + config_.view_lookahead_s);
    const double bottom = std::min(config_.view_ground_z_m, q.z());
    Eigen::Vector3d* pts = view_points_rel_.data() + static_cast<std::size_t>(k) * S;
    for (int s = 0; s < S; ++s) {
      const double z = S == 1 ? q.z() : bottom + (q.z() - bottom) * s / (S - 1);
      pts[s] = Eigen::Vector3d(q.x(), q.y(), z) - p;
    }
    layer_view_active_[static_cast<std::size_t>(k)] = 1;
    unsigned char* violates = view_violates_.data() + static_cast<std::size_t>(k) * N;
    int feasible = 0;
    for (int j = 0; j < N; ++j) {
      violates[j] = view_ok(k, grid_yaw_rad_[static_cast<std::size_t>(j)]) ? 0 : 1;
      feasible += violates[j] == 0;
    }
    if (feasible == 0) {
      // No yaw keeps this column in view (e.g. it lies inside the blind radius when stopping):
      // the constraint says nothing here.
      layer_view_active_[static_cast<std::size_t>(k)] = 0;
      std::fill(violates, violates + N, 0);
      ++out.view_unconstrained_layers;
    }
  }
  base_cost_.assign(graph_.node_cost.begin(), graph_.node_cost.end());
  for (std::size_t n = 0; n < view_violates_.size(); ++n) {
    if (view_violates_[n] == 0) continue;
    graph_.node_cost[n] = kInf;
    ++out.view_infeasible_nodes;
  }
}

bool YawPlanner::view_ok(int layer, double yaw_rad) const {
  if (layer_view_active_[static_cast<std::size_t>(layer)] == 0) return true;
  const int S = config_.view_samples;
  const Eigen::Vector3d* pts = view_points_rel_.data() + static_cast<std::size_t>(layer) * S;
  int seen = 0;
  for (int s = 0; s < S; ++s) {
    if (visibility_->is_visible(pts[s], yaw_rad) && ++seen >= config_.view_required_samples)
      return true;
  }
  return false;
}

void YawPlanner::search(YawPlan& out) {
  auto run = [&](SearchAlgorithm algorithm) {
    if (algorithm == SearchAlgorithm::kDijkstra) {
      dijkstra(graph_, workspace_, result_);
    } else {
      layered_dp(graph_, workspace_, result_);
    }
    out.nodes_expanded += result_.nodes_expanded;
    out.edges_relaxed += result_.edges_relaxed;
  };
  run(config_.search);
  if (!result_.found && out.view_infeasible_nodes > 0) {
    // The view constraint leaves no path within the yaw-rate limit (e.g. the trajectory turns
    // faster than the yaw can follow): soften it, so that the plan violates it on as few
    // layers as possible, and report it.
    for (std::size_t n = 0; n < graph_.node_cost.size(); ++n)
      graph_.node_cost[n] = base_cost_[n] + (view_violates_[n] ? Config::kViewViolationCost : 0.0);
    run(config_.search);
    if (result_.found) {
      out.status = YawPlan::Status::kFallbackViewSoft;
      out.message = "yaw: the view constraint left no path within the yaw-rate limit; planned "
                    "with it softened";
    }
  }
  if (!result_.found && graph_.max_step < graph_.yaws / 2) {
    // Pruning left no path (the reachable band is infeasible): search the full ring.
    const int pruned = graph_.max_step;
    graph_.max_step = graph_.yaws / 2;
    run(SearchAlgorithm::kLayeredDp);  // O(L·N) on the full ring with the quadratic γE
    graph_.max_step = pruned;
    if (result_.found) {
      out.status = YawPlan::Status::kFallbackUnpruned;
      out.message = "yaw: no path within the yaw-rate limit; planned on the unpruned graph";
    }
  }
  out.layer_yaws_rad.resize(static_cast<std::size_t>(config_.layers) + 1);
  out.layer_yaws_rad[0] = grid_yaw_rad_[static_cast<std::size_t>(graph_.anchor)];
  if (!result_.found) {
    out.status = YawPlan::Status::kFallbackHold;
    out.message = "yaw: every reachable node is infeasible (entropy not finite); yaw held";
    std::fill(out.layer_yaws_rad.begin() + 1, out.layer_yaws_rad.end(), out.layer_yaws_rad[0]);
    return;
  }
  out.cost = result_.cost;
  for (int k = 0; k < config_.layers; ++k) {
    out.layer_yaws_rad[static_cast<std::size_t>(k) + 1] =
        grid_yaw_rad_[static_cast<std::size_t>(result_.path[static_cast<std::size_t>(k)])];
  }
  if (out.status == YawPlan::Status::kFallbackUnpruned) {
    // The unpruned path may jump; follow it at the rate limit instead, so that the output
    // still respects ω_max (it may then cross nodes the pruned search found infeasible).
    const double step = config_.max_step_rad();
    for (std::size_t k = 1; k < out.layer_yaws_rad.size(); ++k) {
      const double prev = out.layer_yaws_rad[k - 1];
      out.layer_yaws_rad[k] =
          wrap_angle(prev + std::clamp(angle_diff(out.layer_yaws_rad[k], prev), -step, step));
    }
  }
  for (int k = 0; k < config_.layers; ++k)
    out.view_violations += view_ok(k, out.layer_yaws_rad[static_cast<std::size_t>(k) + 1]) ? 0 : 1;
}

void YawPlanner::plan_baseline(const YawRequest& r, YawPlan& out) {
  const int L = config_.layers;
  const double step = config_.max_step_rad();
  out.layer_yaws_rad.resize(static_cast<std::size_t>(L) + 1);
  out.layer_yaws_rad[0] = wrap_angle(r.yaw_rad);
  double prev = out.layer_yaws_rad[0];
  for (int k = 0; k < L; ++k) {
    double desired = prev;
    if (config_.mode == YawMode::kDifferential) {
      // Yaw along the horizontal velocity (the paper's baseline), held when slow.
      const Eigen::Vector3d& v = layer_v_world_[static_cast<std::size_t>(k)];
      if (std::hypot(v.x(), v.y()) >= config_.min_speed_mps) desired = heading_of(v.x(), v.y());
    } else if (target_active_) {
      const double t_layer = out.layer_times_s[static_cast<std::size_t>(k) + 1];
      const Eigen::Vector3d d =
          r.target->predict_position(t_layer) - layer_p_world_[static_cast<std::size_t>(k)];
      if (std::hypot(d.x(), d.y()) > 1e-6) desired = heading_of(d.x(), d.y());
    }
    // The same rate limit as the planner, so the comparison differs only in the choice.
    prev = wrap_angle(prev + std::clamp(angle_diff(desired, prev), -step, step));
    out.layer_yaws_rad[static_cast<std::size_t>(k) + 1] = prev;
  }
}

void YawPlanner::finish(const YawRequest& r, YawPlan& out) {
  const std::size_t n = out.layer_yaws_rad.size();
  knots_unwrapped_.resize(n);
  // The anchor is the current yaw itself (the grid contains it up to rounding).
  knots_unwrapped_[0] = r.yaw_rad;
  for (std::size_t k = 1; k < n; ++k)
    knots_unwrapped_[k] = unwrap_near(out.layer_yaws_rad[k], knots_unwrapped_[k - 1]);
  out.spline.build(r.t_now_s, config_.layer_dt_s, knots_unwrapped_, r.yaw_rate_rads,
                   config_.max_yaw_rate_rads);
}

}  // namespace earol::yaw
