#include "earol/yaw/layered_graph.hpp"

#include <algorithm>
#include <cmath>

#include "earol/core/error.hpp"

namespace earol::yaw {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

void check_graph(const LayeredYawGraph& g) {
  EAROL_CHECK(g.layers >= 1 && g.yaws >= 2, "LayeredYawGraph needs >= 1 layer and >= 2 yaws, got "
                                                << g.layers << " x " << g.yaws);
  EAROL_CHECK(g.anchor >= 0 && g.anchor < g.yaws,
              "LayeredYawGraph anchor " << g.anchor << " outside [0, " << g.yaws << ")");
  EAROL_CHECK(g.node_cost.size() == static_cast<std::size_t>(g.layers) * g.yaws &&
                  g.step_cost.size() == static_cast<std::size_t>(g.yaws / 2 + 1),
              "LayeredYawGraph cost arrays do not match " << g.layers << " x " << g.yaws);
}

/// The ring of one layer as a search sees it: N yaws, pruning radius s (cells), and whether
/// s covers the whole ring (then no edge is pruned).
struct Ring {
  int n = 0;
  int s = 0;
  bool full = false;
};

/// What both searches start with: a checked graph, dist = +∞ and no parents for every node,
/// an empty result.
Ring start_search(const LayeredYawGraph& g, SearchWorkspace& ws, SearchResult& result) {
  check_graph(g);
  const int s = g.effective_max_step();
  const std::size_t total = static_cast<std::size_t>(g.layers) * g.yaws;
  ws.dist.assign(total, kInf);
  ws.parent.assign(total, -1);
  result.found = false;
  result.cost = kInf;
  result.nodes_expanded = 0;
  result.edges_relaxed = 0;
  return {g.yaws, s, 2 * s + 1 >= g.yaws};
}

/// Calls visit(j, d) for every node j of the ring whose circular distance d to `center` is
/// within the pruning radius: the edges into (Dijkstra's push) or out of (the DP's pull) one
/// node, since d(i, j) is symmetric. The whole ring goes in index order when it is all
/// reachable, else j = center − s … center + s wrapped; the order fixes which of equal-cost
/// paths a search keeps, so both searches share it.
template <typename Visit>
inline void for_each_in_reach(int center, const Ring& ring, Visit&& visit) {
  const int n = ring.n, s = ring.s;
  if (ring.full) {
    for (int j = 0; j < n; ++j) visit(j, LayeredYawGraph::circular_distance(center, j, n));
  } else {
    for (int d = -s; d <= s; ++d) {
      int j = center + d;
      if (j < 0) j += n;
      if (j >= n) j -= n;
      visit(j, d < 0 ? -d : d);
    }
  }
}

// Indexed binary min-heap of node ids keyed by dist[], with decrease-key: each node is in the
// heap at most once, so the heap never holds more than L·N entries (a lazy-deletion heap grows
// with the number of relaxations, ~N times more on the unpruned ring).
struct IndexedHeap {
  const std::vector<double>& key;
  std::vector<int>& heap;  // node ids
  std::vector<int>& pos;   // position in heap, −1 when absent
  bool empty() const { return heap.empty(); }
  void sift_up(std::size_t i) {
    const int n = heap[i];
    const double k = key[static_cast<std::size_t>(n)];
    while (i > 0) {
      const std::size_t p = (i - 1) / 2;
      const int pn = heap[p];
      if (key[static_cast<std::size_t>(pn)] <= k) break;
      heap[i] = pn;
      pos[static_cast<std::size_t>(pn)] = static_cast<int>(i);
      i = p;
    }
    heap[i] = n;
    pos[static_cast<std::size_t>(n)] = static_cast<int>(i);
  }
  void sift_down(std::size_t i) {
    const std::size_t size = heap.size();
    const int n = heap[i];
    const double k = key[static_cast<std::size_t>(n)];
    for (;;) {
      const std::size_t l = 2 * i + 1;
      if (l >= size) break;
      std::size_t c = l;
      if (l + 1 < size &&
          key[static_cast<std::size_t>(heap[l + 1])] < key[static_cast<std::size_t>(heap[l])])
        c = l + 1;
      if (key[static_cast<std::size_t>(heap[c])] >= k) break;
      heap[i] = heap[c];
      pos[static_cast<std::size_t>(heap[i])] = static_cast<int>(i);
      i = c;
    }
    heap[i] = n;
    pos[static_cast<std::size_t>(n)] = static_cast<int>(i);
  }
  /// Insert, or restore the heap order after key[n] decreased.
  void push_or_decrease(int n) {
    const int p = pos[static_cast<std::size_t>(n)];
    if (p < 0) {
      heap.push_back(n);
      sift_up(heap.size() - 1);
    } else {
      sift_up(static_cast<std::size_t>(p));
    }
  }
  int pop() {
    const int top = heap[0];
    pos[static_cast<std::size_t>(top)] = -1;
    const int last = heap.back();
    heap.pop_back();
    if (!heap.empty()) {
      heap[0] = last;
      sift_down(0);
    }
    return top;
  }
};

void reconstruct(const LayeredYawGraph& g, const SearchWorkspace& ws, int goal,
                 SearchResult& result) {
  result.path.resize(static_cast<std::size_t>(g.layers));
  int node = goal;
  for (int k = g.layers - 1; k >= 0; --k) {
    result.path[static_cast<std::size_t>(k)] = node % g.yaws;
    node = ws.parent[static_cast<std::size_t>(node)];
  }
}

/// True when step_cost[d] = c·d² for every d (γE of EAROL Eq. (E) on a uniform ring); c out.
bool quadratic_step_cost(const LayeredYawGraph& g, double& c) {
  const std::vector<double>& e = g.step_cost;
  if (e.size() < 2 || e[0] != 0.0) return false;
  c = e[1];
  if (!(c >= 0.0) || !std::isfinite(c)) return false;
  for (std::size_t d = 2; d < e.size(); ++d) {
    const double want = c * static_cast<double>(d * d);
    if (std::abs(e[d] - want) > 1e-12 * (1.0 + want)) return false;
  }
  return true;
}

/// out[j] = min_i f[i] + c·cd(i, j)² over the ring of n (cd = circular distance), with the
/// argmin, in O(n): the lower envelope of parabolas (Felzenszwalb & Huttenlocher, "Distance
/// transforms of sampled functions", 2012) over the ring unrolled three times, since
/// cd(i, j)² = min over s ∈ {−1, 0, 1} of (i + s·n − j)² for j in [0, n).
void quadratic_ring_transform(const double* f, int n, double c, SearchWorkspace& ws, double* out,
                              int* arg) {
  if (c <= 0.0) {  // no turning cost: every node takes the global minimum
    double best = kInf;
    int best_i = -1;
    for (int i = 0; i < n; ++i) {
      if (f[i] < best) {
        best = f[i];
        best_i = i;
      }
    }
    for (int j = 0; j < n; ++j) {
      out[j] = best;
      arg[j] = best_i;
    }
    return;
  }
  const int m = 3 * n;
  ws.envelope_site.resize(static_cast<std::size_t>(m));
  ws.envelope_bound.resize(static_cast<std::size_t>(m) + 1);
  int* v = ws.envelope_site.data();
  double* z = ws.envelope_bound.data();
  int k = -1;
  for (int q = 0; q < m; ++q) {
    const double fq = f[q % n];
    if (!(fq < kInf)) continue;
    const double hq = fq + c * static_cast<double>(q) * q;
    double sx = -kInf;
    while (k >= 0) {
      const int vk = v[k];
      const double hv = f[vk % n] + c * static_cast<double>(vk) * vk;
      sx = (hq - hv) / (2.0 * c * static_cast<double>(q - vk));
      if (sx > z[k]) break;
      --k;
    }
    ++k;
    v[k] = q;
    z[k] = k == 0 ? -kInf : sx;
    z[k + 1] = kInf;
  }
  if (k < 0) {
    for (int j = 0; j < n; ++j) {
      out[j] = kInf;
      arg[j] = -1;
    }
    return;
  }
  int e = 0;
  for (int j = 0; j < n; ++j) {
    const double p = static_cast<double>(j + n);
    while (z[e + 1] < p) ++e;
    const int q = v[e];
    const double d = p - q;
    out[j] = f[q % n] + c * d * d;
    arg[j] = q % n;
  }
}

}  // namespace

double LayeredYawGraph::path_cost(const std::vector<int>& path) const {
  if (path.size() != static_cast<std::size_t>(layers)) return kInf;
  const int s = effective_max_step();
  double cost = 0.0;
  int prev = anchor;
  for (int k = 0; k < layers; ++k) {
    const int j = path[static_cast<std::size_t>(k)];
    if (j < 0 || j >= yaws) return kInf;
    const int d = circular_distance(prev, j, yaws);
    if (d > s) return kInf;
    cost +=
        node_cost[static_cast<std::size_t>(k) * yaws + j] + step_cost[static_cast<std::size_t>(d)];
    prev = j;
  }
  return cost;
}

void dijkstra(const LayeredYawGraph& g, SearchWorkspace& ws, SearchResult& result) {
  const Ring ring = start_search(g, ws, result);
  const int n = ring.n;
  ws.settled.assign(ws.dist.size(), 0);
  ws.heap_node.clear();
  ws.heap_pos.assign(ws.dist.size(), -1);
  IndexedHeap heap{ws.dist, ws.heap_node, ws.heap_pos};

  // Relax every edge out of `from_index` (grid index in layer k−1, distance base) into layer k.
  auto relax_into = [&](int k, int from_index, int from_node, double base) {
    const double* nc = g.node_cost.data() + static_cast<std::size_t>(k) * n;
    auto relax = [&](int j, int d) {
      ++result.edges_relaxed;
      const double c = nc[j];
      if (!(c < kInf)) return;
      const double nd = base + c + g.step_cost[static_cast<std::size_t>(d)];
      const std::size_t id = static_cast<std::size_t>(k) * n + j;
      if (nd < ws.dist[id]) {
        ws.dist[id] = nd;
        ws.parent[id] = from_node;
        heap.push_or_decrease(static_cast<int>(id));
      }
    };
    for_each_in_reach(from_index, ring, relax);
  };

  relax_into(0, g.anchor, -1, 0.0);
  while (!heap.empty()) {
    const int id = heap.pop();
    const double key = ws.dist[static_cast<std::size_t>(id)];
    ws.settled[static_cast<std::size_t>(id)] = 1;
    ++result.nodes_expanded;
    const int k = id / n;
    if (k == g.layers - 1) {
      // All last-layer nodes are goals (a virtual sink with zero-cost edges): the first one
      // settled is optimal.
      result.found = true;
      result.cost = key;
      reconstruct(g, ws, id, result);
      return;
    }
    relax_into(k + 1, id % n, id, key);
  }
}

void layered_dp(const LayeredYawGraph& g, SearchWorkspace& ws, SearchResult& result) {
  const Ring ring = start_search(g, ws, result);
  const int n = ring.n;
  const double* e = g.step_cost.data();
  double quad_c = 0.0;
  const bool use_envelope = ring.full && quadratic_step_cost(g, quad_c);
  if (use_envelope) {
    ws.envelope_value.resize(static_cast<std::size_t>(n));
    ws.envelope_arg.resize(static_cast<std::size_t>(n));
  }

  // Layer 0 from the anchor.
  for_each_in_reach(g.anchor, ring, [&](int j, int d) {
    const double c = g.node_cost[static_cast<std::size_t>(j)];
    ++result.edges_relaxed;
    if (!(c < kInf)) return;
    ws.dist[static_cast<std::size_t>(j)] = c + e[d];
    ws.parent[static_cast<std::size_t>(j)] = -1;
    ++result.nodes_expanded;
  });
  for (int k = 1; k < g.layers; ++k) {
    const double* prev = ws.dist.data() + static_cast<std::size_t>(k - 1) * n;
    double* cur = ws.dist.data() + static_cast<std::size_t>(k) * n;
    int* par = ws.parent.data() + static_cast<std::size_t>(k) * n;
    const double* nc = g.node_cost.data() + static_cast<std::size_t>(k) * n;
    const int prev_base = (k - 1) * n;
    if (use_envelope) {
      // Unpruned with γE quadratic: the min over the whole ring in O(N) instead of O(N²).
      quadratic_ring_transform(prev, n, quad_c, ws, ws.envelope_value.data(),
                               ws.envelope_arg.data());
      for (int j = 0; j < n; ++j) {
        const double c = nc[j];
        const double best = ws.envelope_value[static_cast<std::size_t>(j)];
        if (!(c < kInf) || !(best < kInf)) continue;
        cur[j] = best + c;
        par[j] = prev_base + ws.envelope_arg[static_cast<std::size_t>(j)];
        ++result.nodes_expanded;
      }
      result.edges_relaxed += 3L * n;
      continue;
    }
    for (int j = 0; j < n; ++j) {
      const double c = nc[j];
      if (!(c < kInf)) continue;
      double best = kInf;
      int best_i = -1;
      for_each_in_reach(j, ring, [&](int i, int d) {
        const double v = prev[i] + e[d];
        if (v < best) {
          best = v;
          best_i = i;
        }
      });
      result.edges_relaxed += ring.full ? n : 2 * ring.s + 1;
      if (best_i < 0 || !(best < kInf)) continue;
      cur[j] = best + c;
      par[j] = prev_base + best_i;
      ++result.nodes_expanded;
    }
  }
  const double* last = ws.dist.data() + static_cast<std::size_t>(g.layers - 1) * n;
  int goal = -1;
  double best = kInf;
  for (int j = 0; j < n; ++j) {
    if (last[j] < best) {
      best = last[j];
      goal = j;
    }
  }
  if (goal < 0) return;
  result.found = true;
  result.cost = best;
  reconstruct(g, ws, (g.layers - 1) * n + goal, result);
}

}  // namespace earol::yaw
