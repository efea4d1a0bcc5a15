// Plane fits against a noiseless analytic plane, PCL's normal estimation, and a Monte Carlo
// check of the propagated plane-parameter covariance.
#include <gtest/gtest.h>
#include <pcl/features/normal_3d.h>
#include <pcl/io/pcd_io.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "common/data_dir.hpp"
#include "earol/core/error.hpp"
#include "earol/mapping/plane_fit.hpp"

namespace earol::mapping {
namespace {

struct Basis {
  Eigen::Vector3d n, u, v;
};

Basis random_basis(std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Basis b;
  b.n = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
  b.u = b.n.unitOrthogonal();
  b.v = b.n.cross(b.u);
  return b;
}

TEST(PlaneFit, ExactOnNoiselessAnalyticPlane) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    const Basis b = random_basis(rng);
    const Eigen::Vector3d c0(100 * u(rng), 100 * u(rng), 10 * u(rng));
    std::vector<Eigen::Vector3d> pts;
    const int k = 5 + trial % 10;
    for (int i = 0; i < k; ++i) pts.push_back(c0 + 0.5 * u(rng) * b.u + 0.5 * u(rng) * b.v);
    const PlaneFit fit = fit_plane(pts);
    ASSERT_TRUE(fit.valid) << trial;
    EXPECT_NEAR(std::abs(fit.normal.dot(b.n)), 1.0, 1e-9) << trial;
    EXPECT_NEAR(fit.normal.norm(), 1.0, 1e-12);
    EXPECT_LT(fit.thickness_m, 1e-6);
    EXPECT_LT(fit.max_distance_m, 1e-8);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& p : pts) mean += p;
    mean /= k;
    EXPECT_LT((fit.centroid - mean).norm(), 1e-9);
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
    cov /= k;
    EXPECT_LT((fit.covariance - cov).norm(), 1e-9);
    EXPECT_EQ(fit.num_points, k);
    // An analytic point off the plane is at its analytic distance.
    EXPECT_NEAR(std::abs(fit.signed_distance(c0 + 0.3 * b.n + 0.2 * b.u)), 0.3, 1e-9);
  }
}

TEST(PlaneFit, RejectsDegenerateAndThickSets) {
  PlaneFitConfig c;
  c.max_point_distance_m = 0.05;
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 6; ++i) line.emplace_back(0.1 * i, 0.2 * i, -0.05 * i);
  EXPECT_FALSE(fit_plane(line, c).valid);
  std::vector<Eigen::Vector3d> two = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0)};
  EXPECT_FALSE(fit_plane(two, c).valid);
  std::vector<Eigen::Vector3d> plane = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0.5, 0.5, 0}};
  EXPECT_TRUE(fit_plane(plane, c).valid);
  plane.back().z() = 0.5;  // an outlier 0.4 m off the fitted plane
  const PlaneFit thick = fit_plane(plane, c);
  EXPECT_FALSE(thick.valid);
  EXPECT_GT(thick.max_distance_m, 0.05);
  c.min_points = 2;
  EXPECT_THROW(c.validate(), Error);
}

TEST(PlaneFit, FlatnessRatioBoundsLambdaMinOverLambdaMid) {
  // Points on a 2 × 1 rectangle (λ_max = 1/3, λ_mid = 1/12 for a uniform grid's limit) lifted
  // by ±h along z: λ_min = h². The fit is valid exactly while h² ≤ ratio · λ_mid.
  std::vector<Eigen::Vector3d> pts;
  const int n = 21;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) pts.emplace_back(2.0 * i / (n - 1) - 1.0, 1.0 * j / (n - 1) - 0.5, 0.0);
  double lambda_mid = 0.0;  // closed form of the grid's y variance
  for (int j = 0; j < n; ++j) lambda_mid += std::pow(1.0 * j / (n - 1) - 0.5, 2) / n;
  PlaneFitConfig c;
  c.max_point_distance_m = 0.0;  // only the eigenvalue tests
  c.max_flatness_ratio = 0.25;
  for (const double rel : {0.2, 0.24, 0.26, 0.4}) {
    const double h = std::sqrt(rel * lambda_mid);
    std::vector<Eigen::Vector3d> lifted = pts;
    for (std::size_t k = 0; k < lifted.size(); ++k) lifted[k].z() = (k % 2 ? h : -h);
    const PlaneFit fit = fit_plane(lifted, c);
    // λ_min of ±h alternating on an odd count: h²(1 − 1/N²); λ_mid from the grid.
    const double lmin = h * h * (1.0 - 1.0 / std::pow(lifted.size(), 2));
    EXPECT_NEAR(fit.eigenvalues(0), lmin, 1e-12);
    EXPECT_NEAR(fit.eigenvalues(1), lambda_mid, 1e-12);
    EXPECT_EQ(fit.valid, lmin <= 0.25 * lambda_mid) << "λ_min/λ_mid = " << lmin / lambda_mid;
  }
  c.max_flatness_ratio = 0.0;
  EXPECT_THROW(c.validate(), Error);
  c.max_flatness_ratio = 1.5;
  EXPECT_THROW(c.validate(), Error);
}

// PCL's normal estimation (pcl::computePointNormal) on the same neighbourhoods: same normal
// up to sign, same surface variation λ0 / (λ0 + λ1 + λ2).
void expect_agrees_with_pcl(const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud, int k, int queries) {
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(cloud);
  std::vector<int> idx;
  std::vector<float> d2;
  int compared = 0;
  for (int q = 0; q < queries; ++q) {
    const std::size_t i = (static_cast<std::size_t>(q) * 7919u) % cloud->size();
    ASSERT_EQ(tree.nearestKSearch((*cloud)[i], k, idx, d2), k);
    std::vector<Eigen::Vector3d> nb;
    for (int j : idx) nb.emplace_back((*cloud)[j].x, (*cloud)[j].y, (*cloud)[j].z);
    PlaneFitConfig c;
    c.max_point_distance_m = 0.0;  // compare every neighbourhood
    c.min_spread_ratio = 0.0;
    const PlaneFit fit = fit_plane(nb, c);
    Eigen::Vector4f params;
    float curvature = 0.0f;
    ASSERT_TRUE(pcl::computePointNormal(*cloud, idx, params, curvature));
    const Eigen::Vector3d n_pcl = params.head<3>().cast<double>().normalized();
    const double lsum = fit.eigenvalues.sum();
    if (lsum <= 0.0 || fit.eigenvalues(1) < 10 * fit.eigenvalues(0)) continue;  // ill-posed normal
    ++compared;
    // PCL computes in float: agree to float accuracy.
    EXPECT_NEAR(std::abs(fit.normal.dot(n_pcl)), 1.0, 2e-4) << "query " << q;
    EXPECT_NEAR(fit.eigenvalues(0) / lsum, curvature, 2e-4) << "query " << q;
  }
  EXPECT_GT(compared, queries / 2);
}

TEST(PlaneFit, AgreesWithPclNormalEstimationOnNoisySurfaces) {
  std::mt19937 rng(32);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::normal_distribution<float> noise(0.0f, 0.01f);
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (int i = 0; i < 20000; ++i) {  // a gently curved surface z = 0.1 sin(x) + noise
    const float x = 5 * u(rng), y = 5 * u(rng);
    cloud->push_back(pcl::PointXYZ(x, y, 0.1f * std::sin(x) + noise(rng)));
  }
  expect_agrees_with_pcl(cloud, 10, 300);
}

TEST(PlaneFit, AgreesWithPclNormalEstimationOnRealScan) {
  EAROL_REQUIRE_DATA("lidar_pair", dir);
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  ASSERT_EQ(pcl::io::loadPCDFile(dir + "/251370668.pcd", *cloud), 0);
  expect_agrees_with_pcl(cloud, 5, 500);
}

TEST(PlaneFit, MomentsGiveTheSamePlane) {
  std::mt19937 rng(33);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 50; ++i) pts.emplace_back(g(rng), 0.5 * g(rng), 0.02 * g(rng));
  const PlaneFit a = fit_plane(pts, PlaneFitConfig{}, 0.01);
  const PlaneFit b = plane_from_moments(50, a.centroid, a.covariance, PlaneFitConfig{}, 0.01);
  EXPECT_TRUE(a.valid);
  EXPECT_TRUE(b.valid);
  EXPECT_NEAR(std::abs(a.normal.dot(b.normal)), 1.0, 1e-12);
  EXPECT_LT((a.eigenvalues - b.eigenvalues).norm(), 1e-12);
  EXPECT_LT((a.param_covariance - b.param_covariance).norm(), 1e-12);
}

// The propagated residual variance J Σ_nc Jᵀ against the empirical variance of
// r = nᵀ(p − c) over many noisy draws of the same neighbourhood.
TEST(PlaneFit, ParameterCovarianceMatchesMonteCarlo) {
  std::mt19937 rng(34);
  std::normal_distribution<double> g(0.0, 1.0);
  const Basis b{Eigen::Vector3d(0.2, -0.3, 0.93).normalized(), {}, {}};
  const Eigen::Vector3d bu = b.n.unitOrthogonal(), bv = b.n.cross(bu);
  const Eigen::Vector3d c0(3.0, -2.0, 1.0);
  std::vector<Eigen::Vector3d> base;
  for (int i = 0; i < 8; ++i) base.push_back(c0 + 0.3 * g(rng) * bu + 0.2 * g(rng) * bv);
  const double sigma = 0.01;
  // Queries: at the centroid (only the offset uncertainty) and 1 m off-centre (tilt too).
  for (const Eigen::Vector3d& query : {c0, Eigen::Vector3d(c0 + 1.0 * bu + 0.5 * bv)}) {
    const int trials = 20000;
    double sum = 0.0, sum2 = 0.0, predicted = 0.0;
    std::vector<Eigen::Vector3d> noisy(base.size());
    for (int t = 0; t < trials; ++t) {
      for (std::size_t i = 0; i < base.size(); ++i)
        noisy[i] = base[i] + sigma * Eigen::Vector3d(g(rng), g(rng), g(rng));
      const PlaneFit fit = fit_plane(noisy, PlaneFitConfig{}, sigma);
      ASSERT_TRUE(fit.has_param_covariance);
      const double sign = fit.normal.dot(b.n) > 0 ? 1.0 : -1.0;
      const double r = sign * fit.signed_distance(query);
      sum += r;
      sum2 += r * r;
      predicted += residual_variance(fit, query, Eigen::Matrix3d::Zero());
    }
    const double mean = sum / trials;
    const double empirical = sum2 / trials - mean * mean;
    predicted /= trials;
    EXPECT_NEAR(predicted / empirical, 1.0, 0.08) << "query " << query.transpose();
  }
}

TEST(PlaneFit, ResidualVarianceAddsThePointNoiseAlongTheNormal) {
  std::vector<Eigen::Vector3d> plane = {
      {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0.01}, {0.5, 0.5, 0}};
  const PlaneFit fit = fit_plane(plane);  // no parameter covariance: paper's nᵀΣn = λ_min
  ASSERT_TRUE(fit.valid);
  EXPECT_FALSE(fit.has_param_covariance);
  const Eigen::Vector3d p(0.3, 0.3, 0.2);
  EXPECT_NEAR(residual_variance(fit, p, Eigen::Matrix3d::Zero()), fit.eigenvalues(0), 1e-15);
  // A beam straight down the normal: its range noise adds fully; bearing noise hardly.
  const Eigen::Vector3d p_sensor(0, 0, -10.0);
  const Eigen::Matrix3d cov = range_bearing_covariance(p_sensor, 0.02, 0.001);
  EXPECT_NEAR(cov(2, 2), 0.02 * 0.02, 1e-15);
  EXPECT_NEAR(cov(0, 0), (10 * 0.001) * (10 * 0.001), 1e-15);
  EXPECT_NEAR(residual_variance(fit, p, cov) - fit.eigenvalues(0), fit.normal.dot(cov * fit.normal),
              1e-15);
  EXPECT_NEAR(fit.normal.dot(cov * fit.normal), 0.02 * 0.02, 1e-5);
}

}  // namespace
}  // namespace earol::mapping
