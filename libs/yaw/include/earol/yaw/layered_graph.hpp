#pragma once
/// \file
/// The layered yaw graph of EAROL section V-B (Fig. "graph for searching yaw sequence") and its
/// shortest-path searches.
///
/// Layer k = 0 … L−1 holds N yaw nodes ψ_j = offset + j·Δψ, j = 0 … N−1, Δψ = 2π/N, covering
/// [−π, π). A virtual source node is the anchor yaw (the vehicle's current yaw), which is grid
/// node `anchor` of a layer −1. An edge (k−1, i) → (k, j) exists when the circular index
/// distance d(i, j) ≤ max_step (the yaw-rate pruning: ω_max·Δt / Δψ cells) and costs
///     node_cost[k·N + j] + step_cost[d(i, j)]
/// with node_cost = α(1 − H̄) + βT (EAROL Eq. (cost), made non-negative: docs/paper-notes.md) and
/// step_cost = γE. Every layer-(L−1) node is a goal. All costs must be ≥ 0 (or +∞ for an
/// infeasible node), which is what makes Dijkstra valid.
///
/// Two searches are provided and tested to agree: `dijkstra` (the paper's algorithm; indexed
/// binary heap with decrease-key; stops at the first settled goal) and `layered_dp` (the same
/// recursion evaluated layer by layer: on a DAG whose edges only go from layer k−1 to k,
/// relaxing in topological order gives exactly Dijkstra's distances, with no heap; unpruned
/// with the quadratic γE it takes the min over the ring in O(N) by a lower envelope of
/// parabolas). Both reuse the buffers of a `SearchWorkspace` and allocate nothing once it has
/// grown to the graph's size.

#include <limits>
#include <vector>

namespace earol::yaw {

struct LayeredYawGraph {
  int layers = 0;                 ///< L, number of planned layers (the anchor excluded)
  int yaws = 0;                   ///< N, nodes per layer
  int anchor = 0;                 ///< grid index of the anchor yaw in layer −1
  int max_step = 0;               ///< pruning: largest allowed |i − j| (circular) per layer
  std::vector<double> node_cost;  ///< L·N, ≥ 0 or +∞ (infeasible)
  std::vector<double> step_cost;  ///< N/2 + 1 entries, indexed by circular distance, ≥ 0

  /// Circular index distance between two nodes of a ring of N.
  static int circular_distance(int i, int j, int n) {
    int d = i - j;
    if (d < 0) d = -d;
    return d <= n - d ? d : n - d;
  }

  /// Effective pruning radius: max_step clamped to N/2 (no pruning).
  int effective_max_step() const {
    const int half = yaws / 2;
    return max_step < 0 ? 0 : (max_step > half ? half : max_step);
  }

  /// Resize the cost arrays for L × N (keeps capacity across calls).
  void resize(int num_layers, int num_yaws) {
    layers = num_layers;
    yaws = num_yaws;
    node_cost.resize(static_cast<std::size_t>(num_layers) * static_cast<std::size_t>(num_yaws));
    step_cost.resize(static_cast<std::size_t>(num_yaws / 2 + 1));
  }

  /// Cost of a full path (path[k] = yaw index in layer k), +∞ when an edge is pruned.
  double path_cost(const std::vector<int>& path) const;
};

/// Result of one search. `path` has one yaw index per layer when found.
struct SearchResult {
  bool found = false;
  double cost = std::numeric_limits<double>::infinity();
  long nodes_expanded = 0;  ///< nodes settled (Dijkstra) or evaluated (DP)
  long edges_relaxed = 0;
  std::vector<int> path;
};

/// Buffers reused across searches (rule of zero; grows to the largest graph, then stays).
class SearchWorkspace {
 public:
  std::vector<double> dist;
  std::vector<int> parent;
  std::vector<unsigned char> settled;
  std::vector<int> heap_node;
  std::vector<int> heap_pos;
  std::vector<int> envelope_site;
  std::vector<double> envelope_bound;
  std::vector<double> envelope_value;
  std::vector<int> envelope_arg;
};

/// Dijkstra's algorithm on the layered graph (indexed binary heap with decrease-key).
void dijkstra(const LayeredYawGraph& graph, SearchWorkspace& workspace, SearchResult& result);

/// The layer-by-layer recursion D_k(j) = c_k(j) + min_{d(i,j) ≤ s} [D_{k−1}(i) + e(d(i,j))];
/// equal to Dijkstra's optimum on this DAG (tested).
void layered_dp(const LayeredYawGraph& graph, SearchWorkspace& workspace, SearchResult& result);

}  // namespace earol::yaw
