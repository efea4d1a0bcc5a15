#pragma once
/// \file
/// `YawPlanner`: perception-aware yaw planning of EAROL section V-B, and the two baselines of
/// the paper's comparison. One call of `plan()` is one receding-horizon step:
///
///   sample layers along p(t) → yaw nodes over [−π, π) → node costs α(1 − H̄) + β_eff·T(ψ)
///   → the way ahead in view (Config::view_*, a hard constraint with a softened fallback)
///   → edge costs γE(ψ) with yaw-rate pruning → Dijkstra (or the equal layered DP)
///   → C¹ spline ψ(t), ψ̇(t) anchored at the current yaw and yaw rate.
///
/// The cost is EAROL Eq. (cost) C = α ΣH_i − β T(ψ) − γ E(ψ), α + β + γ = 1, a reward to
/// maximise; the search minimises the non-negative α(1 − H̄) + βT + γE per node/edge
/// (docs/paper-notes.md), which orders paths identically up to the constant α per layer.
/// β_eff = β · target confidence; with YawRequest::visibility, T(ψ) = 1 at yaws whose FOV does
/// not contain the target, and H̄ comes from whatever SectorEntropySource is given (use
/// `MountEntropySource` for the mount's real field of view, evaluated at each layer's p(t)).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "earol/core/target_estimate.hpp"
#include "earol/core/trajectory.hpp"
#include "earol/yaw/entropy_source.hpp"
#include "earol/yaw/layered_graph.hpp"
#include "earol/yaw/visibility.hpp"
#include "earol/yaw/yaw_spline.hpp"

namespace earol::yaw {

/// How the yaw is chosen: the paper's planner, or one of the baselines.
enum class YawMode {
  kPerceptionAware,  ///< EAROL section V-B
  kDifferential,     ///< yaw along the horizontal velocity (the paper's baseline)
  kFaceTarget,       ///< yaw towards the predicted target
};
const char* to_string(YawMode mode);
YawMode yaw_mode_from_string(const std::string& name);  ///< throws earol::Error when unknown

enum class SearchAlgorithm { kLayeredDp, kDijkstra };

/// The module's one configuration (docs/design.md, code style 2).
struct Config {
  YawMode mode = YawMode::kPerceptionAware;
  /// Both give the same optimum; Dijkstra (the paper's) is faster on the pruned graph since it
  /// stops at the first settled goal. The unpruned fallback always uses the layered DP.
  SearchAlgorithm search = SearchAlgorithm::kDijkstra;
  int layers = 10;                  ///< layers along the trajectory in the horizon
  double layer_dt_s = 0.2;          ///< time between layers [s] (horizon = layers · dt)
  double yaw_resolution_deg = 5.0;  ///< node spacing in each layer [deg]; 360/res nodes
  double max_yaw_rate_rads = 1.5;   ///< |ψ̇| limit of the output curve [rad/s]
  bool prune = true;                ///< yaw-rate pruning of the graph (paper); off = full ring
  double alpha = 0.3;               ///< exploration weight (paper's tracking run: 0.3)
  double beta = 0.6;                ///< tracking weight (paper: 0.6)
  double gamma = 0.1;               ///< yaw-energy weight (paper: 0.1)
  double dead_zone_deg = 10.0;      ///< ψ_th of EAROL Eq. (T): no tracking cost inside [deg]
  double max_target_age_s = 2.0;    ///< older target estimates are ignored [s]
  double min_speed_mps = 0.3;       ///< differential baseline holds its yaw below this [m/s]
  /// The way ahead must stay in view (an addition to the paper's cost, a hard constraint;
  /// active only when YawRequest::visibility is set). The tilted MID360 sees the flight
  /// altitude only towards the front; behind it sees the ground alone
  /// (`MountVisibility::body_elevation_band`). While a layer's horizontal speed exceeds
  /// min_speed_mps, a node (p(t), ψ) is infeasible unless at least view_required_samples of
  /// view_samples points are visible at ψ (`MountVisibility::is_visible`): the points are
  /// spaced evenly on the vertical segment at the look-ahead point q = p(t + view_lookahead_s)
  /// from the ground (view_ground_z_m) up to q's own height (the flight altitude); with
  /// view_samples = 1 only q itself. Seeing any part of that column is enough by default: the
  /// obstacles of the places flown (maze walls) stand on the ground, so a visible foot of the
  /// column shows a wall there. If the constraint leaves no path within the yaw-rate limit,
  /// the plan is searched again with the constraint softened (each violating node costs
  /// kViewViolationCost) and says so: YawPlan::Status::kFallbackViewSoft,
  /// YawPlan::view_violations.
  double view_lookahead_s = 1.0;  ///< look-ahead time along p(t) [s], > 0
  double view_ground_z_m = 0.0;   ///< world height of the ground under the way ahead [m]
  int view_samples = 5;           ///< points on the look-ahead segment, 1 … 100
  int view_required_samples = 1;  ///< of them that must be visible; 0 switches the constraint off

  /// FOV entropy histogram of `MountEntropySource` (mount_entropy_source.hpp).
  int fov_azimuth_bins = 360;          ///< world azimuth bins over 2π, 36 … 3600
  double fov_elevation_bin_deg = 0.5;  ///< elevation bin width [deg], (0, 10]
  /// Occlusion in the FOV entropy: a cell counts only up to the nearest occupied cell of the map
  /// in its direction bin (a depth buffer of the occupied cells' angular footprints). Off: every
  /// cell in the field of view counts, also behind walls.
  bool fov_occlusion = false;
  /// World heights of the cells the FOV entropy counts [m]: cells outside never count (below
  /// the ground and above the mapped ceiling no yaw can observe anything, and their unknown
  /// cells would otherwise keep their 1 bit and their pull on the yaw for ever).
  double fov_z_min_m = -1e9;
  double fov_z_max_m = 1e9;
  /// Score a cell by the expected information gain of observing it once more,
  /// H(l) − [p·H(l + l_hit) + (1 − p)·H(l + l_miss)] with p = σ(l) and the grid's update and
  /// clamps, instead of its entropy H(l): a cell seen often enough no longer attracts the yaw
  /// merely because its clamped log-odds leave some entropy.
  bool fov_information_gain = false;

  /// Node cost of a view-constraint violation in the softened fallback search: more than any
  /// path's other costs over the horizon (≤ L·(α + β + γπ²)), so the fallback first minimises
  /// the number of violating layers.
  static constexpr double kViewViolationCost = 1e3;

  /// Number of yaw nodes per layer.
  int yaw_count() const;
  /// Largest yaw change between layers the search allows: (2/3)·ω_max·Δt (see yaw_spline.hpp,
  /// the 2/3 keeps the C¹ output within ω_max) [rad].
  double max_step_rad() const;
  /// Empty when the configuration makes sense, else what is wrong (names the field).
  std::string problem() const;
  /// Throws earol::Error with `problem()` when it is not empty.
  void validate() const;
};

/// What one receding-horizon step plans from.
struct YawRequest {
  const Trajectory* trajectory = nullptr;  ///< p(t); its start_time_s() maps caller time
  double t_now_s = 0.0;                    ///< caller clock (same as TargetEstimate stamps) [s]
  double yaw_rad = 0.0;                    ///< current yaw (anchor) [rad]
  double yaw_rate_rads = 0.0;              ///< current yaw rate [rad/s]
  /// Optional; used when tracked and fresh, with β scaled by its confidence ∈ [0, 1]
  /// (β_eff = β · confidence: confidence 0 tracks nothing, the yaw then only explores).
  const TargetEstimate* target = nullptr;
  const SectorEntropySource* entropy = nullptr;  ///< optional; H̄ = 0 everywhere without it
  /// Optional mount model (non-owning). With it, a yaw at which the target is not visible
  /// (outside the elevation band or range) costs T = 1, as if maximally off, and the view
  /// constraint (Config::view_*) applies. nullptr: T from the bearing alone, no constraint.
  const MountVisibility* visibility = nullptr;
};

struct YawPlan {
  enum class Status {
    kOk,
    kFallbackViewSoft,  ///< the view constraint left no path; planned with it softened
    kFallbackUnpruned,  ///< the pruned graph had no path; the unpruned one did
    kFallbackHold,      ///< no path at all (every reachable node infeasible): yaw held
    kInvalidInput,      ///< bad config or request; `message` says what; yaw held if finite
  };
  Status status = Status::kInvalidInput;
  std::string message;
  double cost = 0.0;        ///< optimal Σ of α(1 − H̄) + βT + γE over the horizon
  long nodes_expanded = 0;  ///< of the search that produced the plan (summed over fallbacks)
  long edges_relaxed = 0;
  int infeasible_nodes = 0;            ///< nodes whose entropy was not finite
  int view_infeasible_nodes = 0;       ///< nodes that break the view constraint
  int view_unconstrained_layers = 0;   ///< moving layers without any yaw that keeps the view
  /// Layers of the returned plan whose yaw breaks the view constraint (0 unless a fallback).
  int view_violations = 0;
  std::vector<double> layer_times_s;   ///< L + 1 knot times, the anchor first [s]
  std::vector<double> layer_yaws_rad;  ///< L + 1 knot yaws, wrapped, the anchor first [rad]
  YawSpline spline;                    ///< ψ(t), ψ̇(t), ψ̈(t) through the unwrapped knots

  bool usable() const { return !spline.empty(); }
  YawSpline::Sample sample(double t_s) const { return spline.sample(t_s); }
};

const char* to_string(YawPlan::Status status);

/// ψ(dx, dy) of EAROL Eq. (T) with the dead zone: the target's angle off the FOV centre
/// (= body forward axis) from atan2 (docs/paper-notes.md), 0 inside ±ψ_th [rad].
double tracking_offset_rad(const Eigen::Vector3d& p_body_world, double yaw_rad,
                           const Eigen::Vector3d& p_target_world, double dead_zone_rad);
/// T(ψ) of EAROL Eq. (T) through the FOV: 1 (as if maximally off) when `visibility` is given
/// and the target is not visible at that yaw, else (ψ(dx, dy)/π)² with the dead zone.
double tracking_cost_fov(const Eigen::Vector3d& p_body_world, double yaw_rad,
                         const Eigen::Vector3d& p_target_world, double dead_zone_rad,
                         const MountVisibility* visibility);
/// T(ψ) = (ψ(dx, dy)/π)² ∈ [0, 1] (EAROL Eq. (T)).
inline double tracking_cost(double offset_rad) {
  const double x = offset_rad / kPi;
  return x * x;
}
/// E(ψ) = (ψ_t − ψ_{t−1})² with the wrapped difference (EAROL Eq. (E)) [rad²].
inline double energy_cost(double yaw_rad, double previous_yaw_rad) {
  const double d = angle_diff(yaw_rad, previous_yaw_rad);
  return d * d;
}

class YawPlanner {
 public:
  explicit YawPlanner(const Config& config = Config{});

  /// One receding-horizon step (see the file comment). Never throws on bad input: returns a
  /// plan with Status::kInvalidInput and a message instead, holding the current yaw.
  YawPlan plan(const YawRequest& request);
  /// Same, into an existing plan (reuses its buffers: no allocation in steady state).
  void plan(const YawRequest& request, YawPlan& out);

  /// The paper calls α, β, γ dynamic coefficients: change them between calls. Returns the
  /// problem (empty when accepted); rejected weights leave the old ones in place.
  std::string set_weights(double alpha, double beta, double gamma);

  const Config& config() const { return config_; }
  /// The graph of the last perception-aware plan (for tests and benchmarks).
  const LayeredYawGraph& last_graph() const { return graph_; }

 private:
  static bool request_ok(const YawRequest& request);
  std::string check_request(const YawRequest& request) const;
  void sample_layers(const YawRequest& request, YawPlan& out);
  void build_graph(const YawRequest& request, YawPlan& out);
  void view_constraint(const YawRequest& request, YawPlan& out);
  bool view_ok(int layer, double yaw_rad) const;
  void search(YawPlan& out);
  void plan_baseline(const YawRequest& request, YawPlan& out);
  void finish(const YawRequest& request, YawPlan& out);
  void hold(const YawRequest& request, YawPlan& out);

  Config config_;
  std::string config_problem_;  ///< config_.problem(), computed when the config is set
  // Reused buffers (docs/design.md, code style 10).
  std::vector<Eigen::Vector3d> layer_p_world_;
  std::vector<Eigen::Vector3d> layer_v_world_;
  std::vector<double> grid_yaw_rad_;
  std::vector<double> entropy_buffer_;
  std::vector<double> base_cost_;                ///< L·N node costs without the constraint
  std::vector<unsigned char> view_violates_;     ///< L·N: node breaks the view constraint
  std::vector<unsigned char> layer_view_active_;  ///< L: constraint applies at this layer
  std::vector<Eigen::Vector3d> view_points_rel_;  ///< L·view_samples: segment points − p(t)
  const MountVisibility* visibility_ = nullptr;   ///< of the current request
  std::vector<double> knots_unwrapped_;
  LayeredYawGraph graph_;
  SearchWorkspace workspace_;
  SearchResult result_;
  bool target_active_ = false;
  double beta_eff_ = 0.0;  ///< β · target confidence of the current request
};

}  // namespace earol::yaw
