// earol's Euclidean clustering against PCL's EuclideanClusterExtraction (trusted reference).
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "earol/tracking/ring_detector.hpp"

#ifdef EAROL_HAVE_PCL
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#endif

namespace et = earol::tracking;
using Eigen::Vector3d;

namespace {
std::vector<Vector3d> random_blobs(std::mt19937& rng, int blobs, int per_blob) {
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  std::normal_distribution<double> n(0.0, 0.25);
  std::vector<Vector3d> pts;
  for (int b = 0; b < blobs; ++b) {
    const Vector3d c(u(rng), u(rng), 0.3 * u(rng));
    for (int i = 0; i < per_blob; ++i) pts.push_back(c + Vector3d(n(rng), n(rng), n(rng)));
  }
  for (int i = 0; i < 200; ++i) pts.emplace_back(u(rng), u(rng), u(rng));  // scattered noise
  return pts;
}
}  // namespace

TEST(Clustering, SimpleCases) {
  // Two groups 1 m apart, tolerance 0.3: two clusters; tolerance 1.1: one.
  std::vector<Vector3d> pts = {Vector3d(0, 0, 0), Vector3d(0.2, 0, 0), Vector3d(0.4, 0, 0),
                               Vector3d(1.4, 0, 0), Vector3d(1.6, 0, 0)};
  auto c = et::euclidean_clusters(pts, 0.3, 1, 100);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0], (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(c[1], (std::vector<int>{3, 4}));
  EXPECT_EQ(et::euclidean_clusters(pts, 1.1, 1, 100).size(), 1u);
  EXPECT_EQ(et::euclidean_clusters(pts, 0.3, 3, 100).size(), 1u);  // size filter
  EXPECT_TRUE(et::euclidean_clusters({}, 0.3, 1, 10).empty());
}

#ifdef EAROL_HAVE_PCL
TEST(Clustering, SamePartitionAsPcl) {
  std::mt19937 rng(13);
  for (int trial = 0; trial < 4; ++trial) {
    const std::vector<Vector3d> pts = random_blobs(rng, 8 + trial, 150);
    const double tol = 0.15 + 0.1 * trial;
    const auto ours = et::euclidean_clusters(pts, tol, 5, 100000);
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    for (const Vector3d& p : pts) cloud->push_back(pcl::PointXYZ(float(p.x()), float(p.y()), float(p.z())));
    pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
    tree->setInputCloud(cloud);
    std::vector<pcl::PointIndices> ref;
    pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
    ec.setClusterTolerance(tol);
    ec.setMinClusterSize(5);
    ec.setMaxClusterSize(100000);
    ec.setSearchMethod(tree);
    ec.setInputCloud(cloud);
    ec.extract(ref);
    std::vector<std::vector<int>> theirs;
    for (auto& r : ref) {
      std::vector<int> v = r.indices;
      std::sort(v.begin(), v.end());
      theirs.push_back(v);
    }
    std::sort(theirs.begin(), theirs.end(), [](const auto& a, const auto& b) { return a.front() < b.front(); });
    // PCL works in float: a pair within 1e-6 of the tolerance could differ; none here.
    EXPECT_EQ(ours, theirs) << "trial " << trial << " tolerance " << tol;
    EXPECT_GT(ours.size(), 3u);
  }
}
#endif
