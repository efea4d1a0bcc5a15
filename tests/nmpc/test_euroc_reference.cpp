// Real flown trajectories (EuRoC ground truth under $EAROL_DATA_DIR/trajectories, skipped
// visibly without it): the smoothing fit stays within motion-capture accuracy of the
// recorded positions, and the NMPC tracks a few seconds of it on the test plant.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "common/data_dir.hpp"
#include "earol/nmpc/nmpc_controller.hpp"
#include "earol/nmpc/reference_trajectories.hpp"
#include "lag_plant.hpp"

namespace earol::nmpc {
namespace {

void read_positions(const std::string& path, double max_s, std::vector<double>& t,
                    std::vector<Eigen::Vector3d>& p) {
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    double ts, x, y, z;
    ss >> ts >> x >> y >> z;
    if (!t.empty() && ts - t.front() > max_s) break;
    t.push_back(ts);
    p.emplace_back(x, y, z);
  }
}

TEST(EurocReference, FitFollowsTheRecordedFlightAndIsTrackable) {
  EAROL_REQUIRE_DATA("trajectories", dir);
  std::vector<double> t;
  std::vector<Eigen::Vector3d> p;
  read_positions(dir + "/euroc_V1_02_medium.tum", 30.0, t, p);
  ASSERT_GT(t.size(), 1000u);
  const Trajectory fit = fit_trajectory(t, p);
  double sq = 0.0, max_speed = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double tau = t[i] - fit.start_time_s();
    sq += (fit.position(tau) - p[i]).squaredNorm();
    max_speed = std::max(max_speed, fit.velocity(tau).norm());
  }
  const double rms = std::sqrt(sq / t.size());
  EXPECT_LT(rms, 0.01) << "fit residual against the recorded positions";
  EXPECT_GT(max_speed, 0.5) << "the flight moves";
  EXPECT_LT(max_speed, 4.0) << "EuRoC flights stay below about 3 m/s";

  // Three seconds of closed loop from the middle of the flight.
  Config cfg;
  PlatformParams pf;
  NmpcController nmpc(cfg, pf);
  testing::LagPlant plant;
  plant.platform = pf;
  const double t0 = fit.start_time_s() + 10.0;
  const ReferencePoint r0 = sample_reference(fit, constant_yaw(0.0), t0);
  plant.t_s = t0;
  plant.p = r0.p_world;
  plant.v = r0.v_world;
  plant.R = flat_state(r0, ModelParams{}).q_world_body.toRotationMatrix();
  plant.thrust_n = 1.1 * pf.hover_thrust_n();
  double max_err = 0.0;
  while (plant.t_s < t0 + 3.0) {
    const SolveResult r = nmpc.track(plant.odometry(), fit, constant_yaw(0.0));
    for (int i = 0; i < 20; ++i) plant.step(r.command, 1e-3);
    max_err = std::max(max_err, (plant.p - fit.position(plant.t_s - fit.start_time_s())).norm());
  }
  EXPECT_LT(max_err, 0.05);
}

}  // namespace
}  // namespace earol::nmpc
