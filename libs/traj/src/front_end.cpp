#include "earol/traj/front_end.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

#include "earol/core/error.hpp"

namespace earol::traj {

std::string to_string(SearchStatus s) {
  switch (s) {
    case SearchStatus::kFound: return "found";
    case SearchStatus::kStartBlocked: return "start_blocked";
    case SearchStatus::kGoalBlocked: return "goal_blocked";
    case SearchStatus::kNoPath: return "no_path";
    case SearchStatus::kExpansionLimit: return "expansion_limit";
  }
  return "unknown";
}

bool OccupancyView::segment_free(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  const double len = (b - a).norm();
  const int steps = std::max(1, static_cast<int>(std::ceil(len / (0.5 * resolution_m()))));
  for (int k = 0; k <= steps; ++k) {
    if (!is_free(cell_of(a + (b - a) * (static_cast<double>(k) / steps)))) return false;
  }
  return true;
}

DistanceFieldOccupancy::DistanceFieldOccupancy(const DistanceField& field,
                                               const Eigen::Vector3d& bounds_min,
                                               const Eigen::Vector3d& bounds_max,
                                               double resolution_m, double inflation_m)
    : field_(field), origin_(bounds_min), resolution_(resolution_m), inflation_(inflation_m) {
  EAROL_CHECK(resolution_m > 0.0 && std::isfinite(resolution_m),
              "DistanceFieldOccupancy: resolution must be positive, got " << resolution_m);
  EAROL_CHECK(bounds_min.allFinite() && bounds_max.allFinite() &&
                  (bounds_max - bounds_min).minCoeff() > 0.0,
              "DistanceFieldOccupancy: bounds must be finite with max > min");
  dim_ = ((bounds_max - bounds_min) / resolution_m).array().ceil().cast<int>().max(1);
  const double cells = static_cast<double>(dim_.x()) * dim_.y() * dim_.z();
  EAROL_CHECK(cells <= 2e8, "DistanceFieldOccupancy: grid of " << cells
                                << " cells is too large; coarsen the resolution");
  cache_.assign(static_cast<std::size_t>(cells), -1);
}

bool DistanceFieldOccupancy::is_free(const Eigen::Vector3i& cell) const {
  if (!in_bounds(cell)) return false;
  const std::size_t idx = static_cast<std::size_t>(cell.x()) +
                          static_cast<std::size_t>(dim_.x()) *
                              (static_cast<std::size_t>(cell.y()) +
                               static_cast<std::size_t>(dim_.y()) * cell.z());
  signed char& c = cache_[idx];
  if (c < 0) {
    const Eigen::Vector3d p = center_of(cell);
    c = (field_.contains(p) && field_.distance(p) > inflation_) ? 1 : 0;
  }
  return c == 1;
}

namespace {

bool snap_to_free(const OccupancyView& grid, const Eigen::Vector3d& p, int radius,
                  Eigen::Vector3i& cell) {
  const Eigen::Vector3i c0 = grid.cell_of(p);
  if (grid.is_free(c0)) {
    cell = c0;
    return true;
  }
  double best = std::numeric_limits<double>::infinity();
  for (int dz = -radius; dz <= radius; ++dz)
    for (int dy = -radius; dy <= radius; ++dy)
      for (int dx = -radius; dx <= radius; ++dx) {
        const Eigen::Vector3i c = c0 + Eigen::Vector3i(dx, dy, dz);
        const double d2 = (grid.center_of(c) - p).squaredNorm();
        if (d2 < best && grid.is_free(c)) {
          best = d2;
          cell = c;
        }
      }
  return std::isfinite(best);
}

}  // namespace

SearchResult astar_search(const OccupancyView& grid, const Eigen::Vector3d& start,
                          const Eigen::Vector3d& goal, int max_expansions,
                          int snap_radius_cells, double heuristic_weight) {
  SearchResult result;
  if (!start.allFinite() || !goal.allFinite()) {
    result.status = SearchStatus::kNoPath;
    result.message = "start or goal is not finite";
    return result;
  }
  Eigen::Vector3i s_cell, g_cell;
  if (!snap_to_free(grid, start, snap_radius_cells, s_cell)) {
    result.status = SearchStatus::kStartBlocked;
    result.message = "no free cell within " + std::to_string(snap_radius_cells) +
                     " cells of the start";
    return result;
  }
  if (!snap_to_free(grid, goal, snap_radius_cells, g_cell)) {
    result.status = SearchStatus::kGoalBlocked;
    result.message = "no free cell within " + std::to_string(snap_radius_cells) +
                     " cells of the goal";
    return result;
  }
  const Eigen::Vector3i dim = grid.dimensions();
  const std::size_t n = static_cast<std::size_t>(dim.x()) * dim.y() * dim.z();
  auto index = [&](const Eigen::Vector3i& c) {
    return static_cast<std::size_t>(c.x()) +
           static_cast<std::size_t>(dim.x()) *
               (static_cast<std::size_t>(c.y()) + static_cast<std::size_t>(dim.y()) * c.z());
  };
  auto cell_at = [&](std::size_t i) {
    const int x = static_cast<int>(i % dim.x());
    const int y = static_cast<int>((i / dim.x()) % dim.y());
    const int z = static_cast<int>(i / (static_cast<std::size_t>(dim.x()) * dim.y()));
    return Eigen::Vector3i(x, y, z);
  };
  std::vector<float> g_cost(n, std::numeric_limits<float>::infinity());
  std::vector<int> parent(n, -1);
  std::vector<char> closed(n, 0);
  // Open-list entries ordered by f, ties broken towards the smaller heuristic (deeper nodes):
  // the path stays optimal, but the plateaus of equal f in open 3-D space are not flooded.
  struct Entry {
    float f, h;
    std::size_t idx;
    bool operator>(const Entry& o) const { return f > o.f || (f == o.f && h > o.h); }
  };
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  const std::size_t s_idx = index(s_cell), g_idx = index(g_cell);
  const double w_h = std::max(1.0, heuristic_weight);
  auto h = [&](const Eigen::Vector3i& c) {
    return static_cast<float>(w_h * (c - g_cell).cast<double>().norm());
  };
  g_cost[s_idx] = 0.0f;
  open.push(Entry{h(s_cell), h(s_cell), s_idx});
  bool found = false;
  while (!open.empty()) {
    const std::size_t idx = open.top().idx;
    open.pop();
    if (closed[idx]) continue;
    closed[idx] = 1;
    if (idx == g_idx) {
      found = true;
      break;
    }
    if (++result.expansions > max_expansions) {
      result.status = SearchStatus::kExpansionLimit;
      result.message = "A* expanded " + std::to_string(max_expansions) + " cells without reaching the goal";
      return result;
    }
    const Eigen::Vector3i c = cell_at(idx);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (dx == 0 && dy == 0 && dz == 0) continue;
          const Eigen::Vector3i nb = c + Eigen::Vector3i(dx, dy, dz);
          if (!grid.in_bounds(nb)) continue;
          const std::size_t ni = index(nb);
          if (closed[ni] || !grid.is_free(nb)) continue;
          const float step = std::sqrt(static_cast<float>(dx * dx + dy * dy + dz * dz)) *
                             static_cast<float>(std::max(1.0, grid.traversal_cost(nb)));
          const float g_new = g_cost[idx] + step;
          if (g_new < g_cost[ni]) {
            g_cost[ni] = g_new;
            parent[ni] = static_cast<int>(idx);
            const float hn = h(nb);
            open.push(Entry{g_new + hn, hn, ni});
          }
        }
  }
  if (!found) {
    result.status = SearchStatus::kNoPath;
    result.message = "no collision-free path between start and goal on the inflated grid";
    return result;
  }
  std::vector<Eigen::Vector3d> reversed{goal};
  for (int i = parent[g_idx]; i >= 0 && static_cast<std::size_t>(i) != s_idx; i = parent[i]) {
    reversed.push_back(grid.center_of(cell_at(static_cast<std::size_t>(i))));
  }
  reversed.push_back(start);
  result.path.assign(reversed.rbegin(), reversed.rend());
  for (std::size_t i = 1; i < result.path.size(); ++i) {
    result.length_m += (result.path[i] - result.path[i - 1]).norm();
  }
  result.status = SearchStatus::kFound;
  result.message = "path of " + std::to_string(result.path.size()) + " points";
  return result;
}

std::vector<Eigen::Vector3d> shorten_path(const OccupancyView& grid,
                                          const std::vector<Eigen::Vector3d>& path) {
  if (path.size() <= 2) return path;
  std::vector<Eigen::Vector3d> out{path.front()};
  std::size_t anchor = 0;
  while (anchor + 1 < path.size()) {
    std::size_t next = anchor + 1;
    for (std::size_t j = path.size() - 1; j > anchor + 1; --j) {
      if (grid.segment_free(path[anchor], path[j])) {
        next = j;
        break;
      }
    }
    out.push_back(path[next]);
    anchor = next;
  }
  return out;
}

double trapezoid_time(double distance_m, double v_max, double a_max) {
  const double d = std::max(distance_m, 0.0);
  const double d_ramp = v_max * v_max / a_max;  // accelerate + brake
  if (d >= d_ramp) return d / v_max + v_max / a_max;
  return 2.0 * std::sqrt(d / a_max);
}

namespace {
// Time at which the rest-to-rest trapezoidal profile over total length L reaches arc s.
double trapezoid_time_at(double s, double L, double v, double a) {
  const double t_total = trapezoid_time(L, v, a);
  const double v_peak = std::min(v, std::sqrt(a * L));
  const double s_ramp = 0.5 * v_peak * v_peak / a;
  if (s <= s_ramp) return std::sqrt(2.0 * s / a);
  if (s >= L - s_ramp) return t_total - std::sqrt(2.0 * std::max(L - s, 0.0) / a);
  return v_peak / a + (s - s_ramp) / v_peak;
}
}  // namespace

InitialGuess make_initial_guess(const std::vector<Eigen::Vector3d>& path, int pieces,
                                double piece_length_m, double v_max, double a_max) {
  EAROL_CHECK(path.size() >= 2, "make_initial_guess: need at least two path points");
  EAROL_CHECK(v_max > 0.0 && a_max > 0.0 && piece_length_m > 0.0,
              "make_initial_guess: v_max, a_max and piece_length_m must be positive");
  std::vector<double> arc{0.0};
  for (std::size_t i = 1; i < path.size(); ++i) {
    arc.push_back(arc.back() + (path[i] - path[i - 1]).norm());
  }
  const double L = arc.back();
  std::vector<double> knots;  // arc lengths of the waypoints, 0 and L included
  if (pieces > 0) {
    for (int i = 0; i <= pieces; ++i) knots.push_back(L * i / pieces);
  } else {
    knots.push_back(0.0);
    for (std::size_t i = 1; i < path.size(); ++i) {
      const double seg = arc[i] - arc[i - 1];
      const int split = std::max(1, static_cast<int>(std::ceil(seg / piece_length_m - 1e-9)));
      for (int k = 1; k <= split; ++k) knots.push_back(arc[i - 1] + seg * k / split);
    }
    // Drop zero-length pieces (repeated points).
    std::vector<double> unique{knots.front()};
    for (std::size_t i = 1; i < knots.size(); ++i) {
      if (knots[i] - unique.back() > 1e-6 || i + 1 == knots.size()) unique.push_back(knots[i]);
    }
    if (unique.size() >= 3 && unique[unique.size() - 1] - unique[unique.size() - 2] <= 1e-6) {
      unique.erase(unique.end() - 2);
    }
    knots = unique;
    if (knots.size() < 2) knots = {0.0, L};
  }
  auto point_at = [&](double s) {
    auto it = std::upper_bound(arc.begin(), arc.end(), s);
    std::size_t i = std::min<std::size_t>(std::max<std::ptrdiff_t>(it - arc.begin(), 1), arc.size() - 1);
    const double seg = arc[i] - arc[i - 1];
    const double u = seg > 0.0 ? (s - arc[i - 1]) / seg : 0.0;
    return Eigen::Vector3d(path[i - 1] + std::clamp(u, 0.0, 1.0) * (path[i] - path[i - 1]));
  };
  const int M = static_cast<int>(knots.size()) - 1;
  InitialGuess guess;
  guess.inner_waypoints.resize(3, M - 1);
  guess.durations_s.resize(M);
  for (int i = 1; i < M; ++i) guess.inner_waypoints.col(i - 1) = point_at(knots[i]);
  for (int i = 0; i < M; ++i) {
    const double dt = trapezoid_time_at(knots[i + 1], L, v_max, a_max) -
                      trapezoid_time_at(knots[i], L, v_max, a_max);
    guess.durations_s(i) = std::max(dt, 0.05);
  }
  return guess;
}

}  // namespace earol::traj
