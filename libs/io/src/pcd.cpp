// PCD files through PCL's io (see pcd.hpp).
#include "earol/io/pcd.hpp"

#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "earol/core/error.hpp"

namespace earol::io {

namespace {
// PCL prints its I/O errors to the console; a library must not, so they are silenced for the
// call and reported through earol::Error instead.
class QuietPcl {
 public:
  QuietPcl() : previous_(pcl::console::getVerbosityLevel()) {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  }
  ~QuietPcl() { pcl::console::setVerbosityLevel(previous_); }
  QuietPcl(const QuietPcl&) = delete;
  QuietPcl& operator=(const QuietPcl&) = delete;

 private:
  pcl::console::VERBOSITY_LEVEL previous_;
};
// PCL trusts the header's field types and sizes: an unknown type crashes its reader, and it
// copies 4 bytes per coordinate wherever the header puts it. Every field must be of a known
// type, and x, y, z 4-byte floats inside the point.
void check_fields(const pcl::PCLPointCloud2& blob, const std::string& path) {
  bool has_x = false, has_y = false, has_z = false;
  for (const auto& f : blob.fields) {
    EAROL_CHECK(f.datatype >= pcl::PCLPointField::INT8 &&
                    f.datatype <= pcl::PCLPointField::FLOAT64 && f.count >= 1,
                "cannot read PCD '" << path << "': field '" << f.name
                                    << "' has no valid SIZE, TYPE and COUNT");
    if (f.name != "x" && f.name != "y" && f.name != "z") continue;
    EAROL_CHECK(
        f.datatype == pcl::PCLPointField::FLOAT32 && std::uint64_t{f.offset} + 4 <= blob.point_step,
        "cannot read PCD '" << path << "': field " << f.name
                            << " must be a 4-byte float (SIZE 4 TYPE F) inside the point");
    has_x |= f.name == "x";
    has_y |= f.name == "y";
    has_z |= f.name == "z";
  }
  EAROL_CHECK(has_x && has_y && has_z, "PCD '" << path << "' has no x, y, z fields");
}

// PCL's readHeader sizes the cloud's data buffer from the header's WIDTH, HEIGHT and POINTS
// before anything is read: a header that claimed 6.7·10^14 points made it allocate 16 PB. The
// header is read here first, as leniently as PCL reads it (leading digits of a number, SIZE 4
// and COUNT 1 where absent), and the declared data must fit the file: an uncompressed binary
// point takes its size, an ASCII value at least two characters, a compressed (or unknown)
// DATA at most 256 times the file.
void check_declared_size(const std::string& path, std::uintmax_t file_size) {
  std::ifstream in(path, std::ios::binary);
  std::string line, data;
  long double width = 0.0L, height = 1.0L, points = 0.0L;
  std::size_t fields = 0;
  std::vector<long double> sizes, counts;
  const auto leading_number = [](const std::string& tok, long double& out) {
    std::size_t n = 0;
    while (n < tok.size() && tok[n] >= '0' && tok[n] <= '9') ++n;
    if (n == 0) return false;
    out = std::stold(tok.substr(0, std::min<std::size_t>(n, 30)));
    return true;
  };
  for (int n = 0; n < 64 && std::getline(in, line); ++n) {
    std::istringstream ls(line);
    std::string key, tok;
    if (!(ls >> key)) continue;
    // PCL matches a line by its first characters ("POINTS777" is a POINTS line).
    for (const char* k : {"FIELDS", "SIZE", "COUNT", "WIDTH", "HEIGHT", "POINTS", "DATA"})
      if (key.rfind(k, 0) == 0) key = k;
    long double v = 0.0L;
    if (key == "FIELDS") {
      while (ls >> tok) ++fields;
    } else if (key == "SIZE" || key == "COUNT") {
      std::vector<long double>& list = key == "SIZE" ? sizes : counts;
      while (ls >> tok && leading_number(tok, v)) list.push_back(v);
    } else if ((key == "WIDTH" || key == "HEIGHT" || key == "POINTS") && ls >> tok &&
               leading_number(tok, v)) {
      (key == "WIDTH" ? width : key == "HEIGHT" ? height : points) = v;
    } else if (key == "DATA") {
      ls >> data;
      break;
    }
  }
  long double point_step = 0.0L, values = 0.0L;
  for (std::size_t f = 0; f < std::max({fields, sizes.size(), counts.size()}); ++f) {
    const long double count = f < counts.size() ? counts[f] : 1.0L;
    point_step += (f < sizes.size() ? sizes[f] : 4.0L) * count;
    values += count;
  }
  if (point_step <= 0.0L) return;  // nothing declared: PCL's own checks refuse the file
  // At least one point: PCL sizes its buffer from POINTS even where WIDTH or HEIGHT say 0.
  const long double declared = std::max({1.0L, points, width * height});
  const long double size = static_cast<long double>(file_size);
  const long double max_points =
      data.rfind("ascii", 0) == 0 ? size / (2.0L * std::max(values, 1.0L))
      : data.rfind("binary", 0) == 0 && data.rfind("binary_compressed", 0) != 0
          ? size / point_step
          : 256.0L * size / point_step;
  EAROL_CHECK(declared <= max_points,
              "cannot read PCD '" << path << "': the header declares "
                                  << static_cast<double>(declared) << " points of "
                                  << static_cast<double>(point_step) << " bytes, more than the "
                                  << file_size << "-byte file can hold");
}

}  // namespace

void write_pcd(const std::string& path, const std::vector<Eigen::Vector3f>& points_world,
               bool binary) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  cloud.points.reserve(points_world.size());
  for (const Eigen::Vector3f& p : points_world) {
    EAROL_CHECK(p.allFinite(),
                "cannot write '" << path << "': point " << cloud.points.size() << " is not finite");
    cloud.points.emplace_back(p.x(), p.y(), p.z());
  }
  cloud.width = static_cast<std::uint32_t>(cloud.points.size());
  cloud.height = 1;
  cloud.is_dense = true;
  pcl::PCDWriter writer;
  // PCL refuses to write an empty cloud in binary; an empty map is still a valid (ASCII) file.
  const bool as_binary = binary && !cloud.points.empty();
  int rc = -1;
  try {
    const QuietPcl quiet;
    rc = as_binary ? writer.writeBinary(path, cloud) : writer.writeASCII(path, cloud, 9);
  } catch (const std::exception& e) {
    throw Error("cannot write PCD '" + path + "': " + e.what());
  }
  EAROL_CHECK(rc == 0, "cannot write PCD '" << path << "'");
}

std::vector<Eigen::Vector3f> read_pcd_points(const std::string& path) {
  {
    std::ifstream probe(path, std::ios::binary | std::ios::ate);
    EAROL_CHECK(probe, "cannot open PCD '" << path << "': no such file or not readable");
    EAROL_CHECK(probe.tellg() > 0, "PCD '" << path << "' is empty");
  }
  pcl::PCLPointCloud2 blob;
  pcl::PCDReader reader;
  int rc = -1;
  try {
    const QuietPcl quiet;
    // PCL trusts the header's point count and can read past the end of a truncated binary
    // file: check the data size against the file size first.
    Eigen::Vector4f origin;
    Eigen::Quaternionf orientation;
    int version = 0, data_type = 0;
    unsigned int data_idx = 0;
    check_declared_size(path, std::filesystem::file_size(path));
    EAROL_CHECK(
        reader.readHeader(path, blob, origin, orientation, version, data_type, data_idx) == 0,
        "cannot read PCD '" << path << "': malformed header");
    check_fields(blob, path);
    const std::uintmax_t file_size = std::filesystem::file_size(path);
    const std::uintmax_t points = static_cast<std::uintmax_t>(blob.width) * blob.height;
    EAROL_CHECK(points > 0, "PCD '" << path << "' holds no finite points (header says 0)");
    if (data_type == 1) {
      EAROL_CHECK(data_idx + points * blob.point_step <= file_size,
                  "cannot read PCD '" << path << "': truncated (" << points << " points of "
                                      << blob.point_step << " bytes need "
                                      << data_idx + points * blob.point_step << " bytes, file has "
                                      << file_size << ")");
    } else if (data_type == 2) {
      std::uint32_t sizes[2] = {0, 0};
      std::ifstream in(path, std::ios::binary);
      in.seekg(data_idx);
      EAROL_CHECK(in.read(reinterpret_cast<char*>(sizes), 8) &&
                      data_idx + 8 + static_cast<std::uintmax_t>(sizes[0]) <= file_size &&
                      sizes[1] == points * blob.point_step,
                  "cannot read PCD '" << path << "': truncated or corrupt compressed data");
    }
    rc = reader.read(path, blob);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error("cannot read PCD '" + path + "': " + e.what());
  }
  EAROL_CHECK(rc == 0,
              "cannot read PCD '" << path << "': malformed or truncated (PCL error " << rc << ")");
  EAROL_CHECK(
      blob.data.size() >= static_cast<std::uintmax_t>(blob.width) * blob.height * blob.point_step &&
          std::uint64_t{blob.row_step} * blob.height <= blob.data.size(),
      "PCD '" << path << "': the data holds fewer bytes than WIDTH x HEIGHT points");
  pcl::PointCloud<pcl::PointXYZ> cloud;
  pcl::fromPCLPointCloud2(blob, cloud);
  std::vector<Eigen::Vector3f> points;
  points.reserve(cloud.points.size());
  for (const pcl::PointXYZ& p : cloud.points) {
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) {
      points.emplace_back(p.x, p.y, p.z);
    }
  }
  EAROL_CHECK(!points.empty(), "PCD '" << path << "' holds no finite points");
  return points;
}

}  // namespace earol::io
