// Sampled penalties and the full cost against central finite differences, and the C²
// smoothing against its own definition.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "earol/traj/cost.hpp"
#include "earol/traj/penalties.hpp"
#include "earol/traj/primitive_field.hpp"
#include "earol/traj/time_map.hpp"

namespace earol::traj {
namespace {

TEST(SmoothedHinge, IsC2AndMatchesMaxOutsideTheSmoothingBand) {
  const double mu = 0.1;
  double d = 0.0;
  EXPECT_EQ(smoothed_hinge(-1.0, mu, &d), 0.0);
  EXPECT_EQ(d, 0.0);
  EXPECT_NEAR(smoothed_hinge(2.0, mu, &d), 2.0 - 0.05, 1e-15);
  EXPECT_EQ(d, 1.0);
  // Value, slope and curvature agree from both sides of 0 and mu.
  auto f = [&](double x) { double g; return smoothed_hinge(x, mu, &g); };
  auto df = [&](double x) { double g; smoothed_hinge(x, mu, &g); return g; };
  for (double x0 : {0.0, mu}) {
    const double e = 1e-7;
    EXPECT_NEAR(f(x0 - e), f(x0 + e), 1e-6);
    EXPECT_NEAR(df(x0 - e), df(x0 + e), 1e-6);
    const double h = 1e-4;
    const double curv_left = (df(x0 - h) - df(x0 - 2 * h)) / h;
    const double curv_right = (df(x0 + 2 * h) - df(x0 + h)) / h;
    EXPECT_NEAR(curv_left, curv_right, 0.1);  // second derivative continuous (jump would be ~60)
  }
  // The derivative matches finite differences inside the band.
  for (double x : {0.01, 0.05, 0.09}) {
    EXPECT_NEAR(df(x), (f(x + 1e-7) - f(x - 1e-7)) / 2e-7, 1e-6);
  }
}

struct Scenario {
  Eigen::Matrix3Xd head = Eigen::Matrix3Xd::Zero(3, 3);
  Eigen::Matrix3Xd tail = Eigen::Matrix3Xd::Zero(3, 3);
  Eigen::Matrix3Xd Q;
  Eigen::VectorXd T;
  PrimitiveField field;
};

Scenario make_scenario() {
  Scenario sc;
  sc.head.col(1) = Eigen::Vector3d(0.5, 0.0, 0.0);
  sc.tail.col(0) = Eigen::Vector3d(6.0, 0.4, 1.0);
  sc.Q.resize(3, 3);
  sc.Q << 1.5, 3.0, 4.5,  //
      0.3, -0.2, 0.5,     //
      1.0, 1.2, 0.9;
  sc.T.resize(4);
  sc.T << 1.1, 0.9, 1.2, 1.0;
  sc.field = PrimitiveField(Eigen::Vector3d(-5, -5, -5), Eigen::Vector3d(15, 5, 5));
  Cylinder c;
  c.center_xy = Eigen::Vector2d(3.0, 0.55);
  c.radius_m = 0.3;
  sc.field.add(c);
  return sc;
}

// Penalty-only objective K(Q, T) and its gradient through MINCO.
double penalty_objective(const Config& cfg, const Scenario& sc, const Eigen::Matrix3Xd& Q,
                         const Eigen::VectorXd& T, Eigen::Matrix3Xd* gQ, Eigen::VectorXd* gT) {
  Minco minco(cfg.s);
  minco.set_conditions(sc.head, sc.tail, static_cast<int>(T.size()));
  minco.set_parameters(Q, T);
  Minco::Coefficients gc = Minco::Coefficients::Zero(minco.coefficients().rows(), 3);
  Eigen::VectorXd gTp = Eigen::VectorXd::Zero(T.size());
  const PenaltyTerms terms = add_sampled_penalties(cfg, minco, &sc.field, gc, gTp);
  if (gQ) minco.propagate_gradient(gc, gTp, *gQ, *gT);
  return terms.weighted;
}

void check_penalty_gradient(const Config& cfg, const std::string& name) {
  const Scenario sc = make_scenario();
  Eigen::Matrix3Xd gQ;
  Eigen::VectorXd gT;
  const double k0 = penalty_objective(cfg, sc, sc.Q, sc.T, &gQ, &gT);
  ASSERT_GT(k0, 0.0) << name << " is not active at the test point";
  const double h = 1e-6;
  Eigen::Matrix3Xd nQ(3, sc.Q.cols());
  for (int i = 0; i < sc.Q.cols(); ++i)
    for (int a = 0; a < 3; ++a) {
      Eigen::Matrix3Xd Qp = sc.Q, Qm = sc.Q;
      Qp(a, i) += h;
      Qm(a, i) -= h;
      nQ(a, i) = (penalty_objective(cfg, sc, Qp, sc.T, nullptr, nullptr) -
                  penalty_objective(cfg, sc, Qm, sc.T, nullptr, nullptr)) / (2 * h);
    }
  Eigen::VectorXd nT(sc.T.size());
  for (int i = 0; i < sc.T.size(); ++i) {
    Eigen::VectorXd Tp = sc.T, Tm = sc.T;
    Tp(i) += h;
    Tm(i) -= h;
    nT(i) = (penalty_objective(cfg, sc, sc.Q, Tp, nullptr, nullptr) -
             penalty_objective(cfg, sc, sc.Q, Tm, nullptr, nullptr)) / (2 * h);
  }
  EXPECT_LT((gQ - nQ).norm(), 1e-4 * nQ.norm()) << name << "\n" << gQ << "\nvs\n" << nQ;
  EXPECT_LT((gT - nT).norm(), 1e-4 * nT.norm())
      << name << "\n" << gT.transpose() << "\nvs\n" << nT.transpose();
}

Config penalty_only(double wv, double wa, double wj, double wo) {
  Config cfg;
  cfg.weight_velocity = wv;
  cfg.weight_acceleration = wa;
  cfg.weight_jerk = wj;
  cfg.weight_obstacle = wo;
  cfg.max_vel_mps = 1.3;
  cfg.max_acc_mps2 = 1.0;
  cfg.max_jerk_mps3 = 2.0;
  cfg.clearance_m = 0.5;
  cfg.smoothing_feasibility = 0.05;
  cfg.smoothing_obstacle_m = 0.05;
  return cfg;
}

TEST(Penalties, VelocityGradientMatchesFiniteDifferences) {
  check_penalty_gradient(penalty_only(1.0, 0, 0, 0), "J_v");
}
TEST(Penalties, AccelerationGradientMatchesFiniteDifferences) {
  check_penalty_gradient(penalty_only(0, 1.0, 0, 0), "J_a");
}
TEST(Penalties, JerkGradientMatchesFiniteDifferences) {
  check_penalty_gradient(penalty_only(0, 0, 1.0, 0), "J_j");
}
TEST(Penalties, ObstacleGradientMatchesFiniteDifferences) {
  check_penalty_gradient(penalty_only(0, 0, 0, 1.0), "J_o");
}
TEST(Penalties, AllTermsWithSimpsonGradientMatchesFiniteDifferences) {
  Config cfg = penalty_only(1.0, 1.0, 1.0, 1.0);
  cfg.quadrature = Quadrature::kSimpson;
  check_penalty_gradient(cfg, "all terms, Simpson");
}

TEST(Penalties, QuadratureIntegratesAConstantViolationExactly) {
  // A straight line at constant speed: J_v must equal T_total · φ(violation).
  Config cfg = penalty_only(1.0, 0, 0, 0);
  cfg.max_vel_mps = 1.0;
  for (Quadrature q : {Quadrature::kTrapezoid, Quadrature::kSimpson}) {
    cfg.quadrature = q;
    Minco minco(3);
    Eigen::Matrix3Xd head = Eigen::Matrix3Xd::Zero(3, 3), tail = Eigen::Matrix3Xd::Zero(3, 3);
    head.col(1) = Eigen::Vector3d(2.0, 0, 0);
    tail.col(0) = Eigen::Vector3d(6.0, 0, 0);
    tail.col(1) = Eigen::Vector3d(2.0, 0, 0);
    minco.set_conditions(head, tail, 2);
    Eigen::Matrix3Xd Q(3, 1);
    Q << 2.0, 0, 0;
    Eigen::VectorXd T(2);
    T << 1.0, 2.0;
    minco.set_parameters(Q, T);
    Minco::Coefficients gc = Minco::Coefficients::Zero(12, 3);
    Eigen::VectorXd gT = Eigen::VectorXd::Zero(2);
    const PenaltyTerms terms = add_sampled_penalties(cfg, minco, nullptr, gc, gT);
    double dphi;
    EXPECT_NEAR(terms.velocity, 3.0 * smoothed_hinge(3.0, cfg.smoothing_feasibility, &dphi),
                1e-9);
  }
}

TEST(TrajectoryCost, FullCostGradientMatchesFiniteDifferences) {
  const Scenario sc = make_scenario();
  for (int s : {2, 3, 4}) {
    Config cfg = penalty_only(10.0, 10.0, 1.0, 100.0);
    cfg.s = s;
    cfg.weight_time = 5.0;
    Eigen::Matrix3Xd head = Eigen::Matrix3Xd::Zero(3, s), tail = Eigen::Matrix3Xd::Zero(3, s);
    head.leftCols(std::min(s, 3)) = sc.head.leftCols(std::min(s, 3));
    tail.leftCols(std::min(s, 3)) = sc.tail.leftCols(std::min(s, 3));
    TrajectoryCost cost(cfg, head, tail, 4, &sc.field);
    const Eigen::VectorXd x = cost.pack(sc.Q, sc.T);
    Eigen::VectorXd g, gdummy;
    const double f0 = cost.evaluate(x, g);
    ASSERT_TRUE(std::isfinite(f0));
    EXPECT_GT(cost.last_breakdown().penalties.obstacle, 0.0);
    EXPECT_GT(cost.last_breakdown().penalties.velocity, 0.0);
    Eigen::VectorXd n(x.size());
    const double h = 1e-6;
    for (int i = 0; i < x.size(); ++i) {
      Eigen::VectorXd xp = x, xm = x;
      xp(i) += h;
      xm(i) -= h;
      n(i) = (cost.evaluate(xp, gdummy) - cost.evaluate(xm, gdummy)) / (2 * h);
    }
    EXPECT_LT((g - n).norm(), 1e-4 * n.norm()) << "s = " << s << "\n"
                                                 << g.transpose() << "\n" << n.transpose();
  }
}

TEST(TrajectoryCost, FixedWaypointsOptimiseOnlyTimes) {
  const Scenario sc = make_scenario();
  Config cfg;
  TrajectoryCost cost(cfg, sc.head, sc.tail, 4, nullptr, false, sc.Q);
  EXPECT_EQ(cost.dimension(), 4);
  const Eigen::VectorXd x = cost.pack(sc.Q, sc.T);
  Eigen::VectorXd g, gd;
  cost.evaluate(x, g);
  for (int i = 0; i < 4; ++i) {
    Eigen::VectorXd xp = x, xm = x;
    xp(i) += 1e-6;
    xm(i) -= 1e-6;
    const double fd = (cost.evaluate(xp, gd) - cost.evaluate(xm, gd)) / 2e-6;
    EXPECT_NEAR(g(i), fd, 1e-4 * std::max(1.0, std::abs(fd)));
  }
  Eigen::VectorXd bad = x;
  bad(0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(std::isinf(cost.evaluate(bad, gd)));
}

TEST(PrimitiveField, DistanceGradientMatchesFiniteDifferences) {
  PrimitiveField field;
  Cylinder c;
  c.center_xy = Eigen::Vector2d(1.0, 2.0);
  c.radius_m = 0.5;
  c.z_min = 0.0;
  c.z_max = 2.0;
  field.add(c);
  Box b;
  b.min_corner = Eigen::Vector3d(4, 0, 0);
  b.max_corner = Eigen::Vector3d(5, 3, 2);
  field.add(b);
  // Points around each primitive (inflated by 0.8 m), so that interiors, faces, edges and
  // corners of both are sampled, plus points anywhere in the scene.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto in = [&](const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    return Eigen::Vector3d(lo.x() + (hi.x() - lo.x()) * u01(rng),
                           lo.y() + (hi.y() - lo.y()) * u01(rng),
                           lo.z() + (hi.z() - lo.z()) * u01(rng));
  };
  const Eigen::Vector3d inflate = Eigen::Vector3d::Constant(0.8);
  std::vector<Eigen::Vector3d> points;
  for (int k = 0; k < 200; ++k) {
    points.push_back(in(b.min_corner - inflate, b.max_corner + inflate));
    points.push_back(in(Eigen::Vector3d(0.5, 1.5, 0.0) - inflate,
                        Eigen::Vector3d(1.5, 2.5, 2.0) + inflate));
    points.push_back(in(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(6, 6, 3)));
  }
  // The field is only piecewise smooth (medial surfaces inside each primitive and between
  // them): a point whose one-sided differences disagree lies on a kink and has no gradient.
  const double h = 1e-6;
  int checked = 0, kinks = 0, inside_box = 0, box_edge_or_corner = 0, inside_cylinder = 0,
      cylinder_rim = 0;
  for (const Eigen::Vector3d& p : points) {
    Eigen::Vector3d g;
    const double d = field.distance(p, &g);
    EXPECT_EQ(field.distance(p), d);
    Eigen::Vector3d n, forward, backward;
    for (int a = 0; a < 3; ++a) {
      Eigen::Vector3d pp = p, pm = p;
      pp(a) += h;
      pm(a) -= h;
      forward(a) = (field.distance(pp) - d) / h;
      backward(a) = (d - field.distance(pm)) / h;
      n(a) = (field.distance(pp) - field.distance(pm)) / (2 * h);
    }
    if ((forward - backward).norm() > 1e-3) {
      ++kinks;
      continue;
    }
    ++checked;
    EXPECT_LT((g - n).norm(), 1e-6) << "p = " << p.transpose() << "\n  g = " << g.transpose()
                                    << "\n fd = " << n.transpose();
    EXPECT_NEAR(g.norm(), 1.0, 1e-9) << "p = " << p.transpose();
    // Which part of which primitive is nearest (from the primitives' own distances).
    const double d_box = box_distance(b, p, nullptr);
    const double d_cyl = cylinder_distance(c, p, nullptr);
    const Eigen::Vector3d q = (p - 0.5 * (b.min_corner + b.max_corner)).cwiseAbs() -
                              0.5 * (b.max_corner - b.min_corner);
    const double dr = (p.head<2>() - c.center_xy).norm() - c.radius_m;
    const double dz = std::abs(p.z() - 1.0) - 1.0;
    if (d_box < d_cyl) {
      if (d < 0.0) ++inside_box;
      if ((q.array() > 0.0).count() >= 2) ++box_edge_or_corner;
    } else {
      if (d < 0.0) ++inside_cylinder;
      if (dr > 0.0 && dz > 0.0) ++cylinder_rim;
    }
  }
  // Kinks are a measure-zero set: a 2 µm stencil straddles one for almost no random point.
  EXPECT_LE(kinks, 3);
  EXPECT_GE(checked, 590);
  EXPECT_GE(inside_box, 20);
  EXPECT_GE(box_edge_or_corner, 50);
  EXPECT_GE(inside_cylinder, 10);
  EXPECT_GE(cylinder_rim, 20);
  EXPECT_NEAR(field.distance(Eigen::Vector3d(1.0, 2.0, 1.0)), -0.5, 1e-12);
  EXPECT_NEAR(field.distance(Eigen::Vector3d(1.0, 3.0, 1.0)), 0.5, 1e-12);
  EXPECT_NEAR(field.distance(Eigen::Vector3d(1.0, 2.0, 3.0)), 1.0, 1e-12);
  EXPECT_NEAR(field.distance(Eigen::Vector3d(6.0, 1.0, 1.0)), 1.0, 1e-12);
  EXPECT_NEAR(field.distance(Eigen::Vector3d(4.5, 1.5, 1.0)), -0.5, 1e-12);
}

}  // namespace
}  // namespace earol::traj
