// Statistical outlier removal of a world's point cloud through PCL (see world_yaml.hpp).
#include <cmath>

#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "earol/core/error.hpp"
#include "earol/io/world_yaml.hpp"

namespace earol::io {

std::vector<Eigen::Vector3f> remove_statistical_outliers(const std::vector<Eigen::Vector3f>& points,
                                                         int neighbours, double std_ratio,
                                                         std::size_t* removed) {
  EAROL_CHECK(neighbours >= 1, "outlier removal: neighbours must be >= 1, got " << neighbours);
  EAROL_CHECK(std::isfinite(std_ratio) && std_ratio > 0.0,
              "outlier removal: std_ratio must be > 0, got " << std_ratio);
  if (removed) *removed = 0;
  if (points.size() <= static_cast<std::size_t>(neighbours)) return points;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->reserve(points.size());
  for (const Eigen::Vector3f& p : points) {
    EAROL_CHECK(p.allFinite(), "outlier removal: a point is not finite");
    cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  }
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
  sor.setInputCloud(cloud);
  sor.setMeanK(neighbours);
  sor.setStddevMulThresh(std_ratio);
  pcl::Indices kept;
  sor.filter(kept);
  std::vector<Eigen::Vector3f> out;
  out.reserve(kept.size());
  for (const auto i : kept) out.push_back(points[static_cast<std::size_t>(i)]);
  if (removed) *removed = points.size() - out.size();
  return out;
}

}  // namespace earol::io
