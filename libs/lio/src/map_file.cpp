#include "earol/lio/map_file.hpp"

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "earol/core/error.hpp"

namespace earol::lio {

namespace {

constexpr char kMagic[8] = {'E', 'A', 'R', 'O', 'L', 'M', 'A', 'P'};

std::string file_of(const std::string& dir) {
  return (std::filesystem::path(dir) / "earol_map.bin").string();
}

class Writer {
 public:
  template <class T>
  void put(const T& v) {
    const char* p = reinterpret_cast<const char*>(&v);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));
  }
  void put_count(std::size_t n) { put(static_cast<std::uint64_t>(n)); }
  template <class Derived>
  void put_dense(const Eigen::DenseBase<Derived>& m) {
    for (Eigen::Index j = 0; j < m.cols(); ++j)
      for (Eigen::Index i = 0; i < m.rows(); ++i) put(static_cast<double>(m(i, j)));
  }
  void put_pose(const Eigen::Isometry3d& T) {
    put_dense(Mat3(T.linear()));
    put_dense(Vec3(T.translation()));
  }
  const std::vector<char>& bytes() const { return bytes_; }

 private:
  std::vector<char> bytes_;
};

class Reader {
 public:
  Reader(std::vector<char> bytes, std::string file)
      : bytes_(std::move(bytes)), file_(std::move(file)) {}
  template <class T>
  T get(const char* what) {
    need(sizeof(T), what);
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  /// A count whose elements (at least `min_bytes_each`) fit in the rest of the file.
  std::size_t get_count(const char* what, std::size_t min_bytes_each) {
    const auto n = get<std::uint64_t>(what);
    EAROL_CHECK(min_bytes_each == 0 || n <= (bytes_.size() - pos_) / min_bytes_each,
                "map file " << file_ << " is truncated or corrupt: " << what << " count " << n
                            << " does not fit in the remaining " << bytes_.size() - pos_
                            << " bytes");
    return static_cast<std::size_t>(n);
  }
  double get_double(const char* what) { return get<double>(what); }
  Mat3 get_mat3(const char* what) {
    Mat3 m;
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) m(i, j) = get_double(what);
    return m;
  }
  Vec3 get_vec3(const char* what) {
    Vec3 v;
    for (int i = 0; i < 3; ++i) v[i] = get_double(what);
    return v;
  }
  Eigen::Isometry3d get_pose(const char* what) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = get_mat3(what);
    T.translation() = get_vec3(what);
    return T;
  }
  bool at_end() const { return pos_ == bytes_.size(); }
  const std::string& file() const { return file_; }

 private:
  void need(std::size_t n, const char* what) const {
    EAROL_CHECK(bytes_.size() - pos_ >= n,
                "map file " << file_ << " is truncated: it ends while reading " << what);
  }
  std::vector<char> bytes_;
  std::string file_;
  std::size_t pos_ = 0;
};

}  // namespace

void save_site_map(const std::string& dir, const SiteMap& map) {
  EAROL_CHECK(map.views_world.empty() || map.views_world.size() == map.points_world.size(),
              "save_site_map: " << map.views_world.size() << " view directions for "
                                << map.points_world.size() << " points");
  Writer w;
  for (char c : kMagic) w.put(c);
  w.put(static_cast<std::uint32_t>(kMapFormatVersion));
  // Descriptor parameters.
  w.put(static_cast<std::int32_t>(map.sh.max_degree));
  w.put_count(map.sh.shell_edges_m.size());
  for (double e : map.sh.shell_edges_m) w.put(e);
  w.put(static_cast<std::int32_t>(map.scan_context.rings));
  w.put(static_cast<std::int32_t>(map.scan_context.sectors));
  w.put(map.scan_context.max_radius_m);
  w.put(map.scan_context.height_offset_m);
  // Keyframes.
  w.put_count(map.keyframes.size());
  for (const Keyframe& kf : map.keyframes.keyframes()) {
    w.put_pose(kf.T_world_body);
    w.put_dense(kf.R_level_body);
    w.put(static_cast<std::int64_t>(kf.sh.num_points));
    w.put_count(static_cast<std::size_t>(kf.sh.energies.size()));
    w.put_dense(kf.sh.energies);
    w.put_count(static_cast<std::size_t>(kf.scan_context.matrix.rows()));
    w.put_count(static_cast<std::size_t>(kf.scan_context.matrix.cols()));
    w.put_dense(kf.scan_context.matrix);
    w.put_count(static_cast<std::size_t>(kf.scan_context.ring_key.size()));
    w.put_dense(kf.scan_context.ring_key);
  }
  // Matching-map points and views.
  w.put_count(map.points_world.size());
  for (const Vec3& p : map.points_world) w.put_dense(p);
  w.put_count(map.views_world.size());
  for (const Vec3& v : map.views_world) w.put_dense(v);
  // Pose graph edges.
  w.put_count(map.edges.size());
  for (const PoseGraphEdge& e : map.edges) {
    w.put(static_cast<std::int32_t>(e.from));
    w.put(static_cast<std::int32_t>(e.to));
    w.put_pose(e.T_from_to);
    w.put_dense(e.information);
    w.put(static_cast<std::uint8_t>(e.loop_closure ? 1 : 0));
  }

  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  EAROL_CHECK(!ec, "cannot create map directory " << dir << ": " << ec.message());
  const std::string file = file_of(dir);
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  EAROL_CHECK(out, "cannot open map file " << file << " for writing");
  out.write(w.bytes().data(), static_cast<std::streamsize>(w.bytes().size()));
  out.close();
  EAROL_CHECK(out, "cannot write map file " << file);
}

SiteMap load_site_map(const std::string& dir) {
  const std::string file = file_of(dir);
  std::ifstream in(file, std::ios::binary);
  EAROL_CHECK(in, "cannot open map file " << file);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Reader r(std::move(bytes), file);
  char magic[8];
  for (char& c : magic) c = r.get<char>("the magic");
  EAROL_CHECK(std::memcmp(magic, kMagic, sizeof(kMagic)) == 0,
              "map file " << file << " is not an earol map (no EAROLMAP magic)");
  const auto version = r.get<std::uint32_t>("the format version");
  EAROL_CHECK(version == kMapFormatVersion, "map file " << file << " has format version " << version
                                                        << ", this build reads version "
                                                        << kMapFormatVersion);
  SiteMap map;
  map.sh.max_degree = r.get<std::int32_t>("sh.max_degree");
  map.sh.shell_edges_m.resize(r.get_count("sh.shell_edges_m", sizeof(double)));
  for (double& e : map.sh.shell_edges_m) e = r.get_double("sh.shell_edges_m");
  map.scan_context.rings = r.get<std::int32_t>("scan_context.rings");
  map.scan_context.sectors = r.get<std::int32_t>("scan_context.sectors");
  map.scan_context.max_radius_m = r.get_double("scan_context.max_radius_m");
  map.scan_context.height_offset_m = r.get_double("scan_context.height_offset_m");
  map.sh.validate();
  map.scan_context.validate();

  const std::size_t n_kf = r.get_count("keyframes", 8 * 21);
  for (std::size_t k = 0; k < n_kf; ++k) {
    Keyframe kf;
    kf.T_world_body = r.get_pose("a keyframe pose");
    kf.R_level_body = r.get_mat3("a keyframe levelling");
    kf.sh.num_points = static_cast<int>(r.get<std::int64_t>("a keyframe's point count"));
    kf.sh.energies.resize(static_cast<Eigen::Index>(r.get_count("a descriptor", sizeof(double))));
    for (Eigen::Index i = 0; i < kf.sh.energies.size(); ++i)
      kf.sh.energies[i] = r.get_double("a descriptor");
    const std::size_t rows = r.get_count("Scan Context rows", 0);
    const std::size_t cols = r.get_count("Scan Context columns", 0);
    EAROL_CHECK(static_cast<int>(rows) == map.scan_context.rings &&
                    static_cast<int>(cols) == map.scan_context.sectors,
                "map file " << file << ": keyframe " << k << " has a " << rows << "x" << cols
                            << " Scan Context, the map's parameters say " << map.scan_context.rings
                            << "x" << map.scan_context.sectors);
    kf.scan_context.matrix.resize(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
    for (Eigen::Index j = 0; j < kf.scan_context.matrix.cols(); ++j)
      for (Eigen::Index i = 0; i < kf.scan_context.matrix.rows(); ++i)
        kf.scan_context.matrix(i, j) = r.get_double("a Scan Context");
    kf.scan_context.ring_key.resize(
        static_cast<Eigen::Index>(r.get_count("a ring key", sizeof(double))));
    for (Eigen::Index i = 0; i < kf.scan_context.ring_key.size(); ++i)
      kf.scan_context.ring_key[i] = r.get_double("a ring key");
    EAROL_CHECK(kf.sh.energies.size() == map.sh.size(),
                "map file " << file << ": keyframe " << k << " has a descriptor of size "
                            << kf.sh.energies.size() << ", the map's parameters say "
                            << map.sh.size());
    map.keyframes.add(std::move(kf));
  }
  map.points_world.resize(r.get_count("map points", 3 * sizeof(double)));
  for (Vec3& p : map.points_world) p = r.get_vec3("the map points");
  map.views_world.resize(r.get_count("view directions", 3 * sizeof(double)));
  for (Vec3& v : map.views_world) v = r.get_vec3("the view directions");
  EAROL_CHECK(map.views_world.empty() || map.views_world.size() == map.points_world.size(),
              "map file " << file << ": " << map.views_world.size() << " view directions for "
                          << map.points_world.size() << " points");
  map.edges.resize(r.get_count("graph edges", 8 + 8 * 48 + 1));
  for (std::size_t k = 0; k < map.edges.size(); ++k) {
    PoseGraphEdge& e = map.edges[k];
    e.from = r.get<std::int32_t>("a graph edge");
    e.to = r.get<std::int32_t>("a graph edge");
    e.T_from_to = r.get_pose("a graph edge");
    for (int j = 0; j < 6; ++j)
      for (int i = 0; i < 6; ++i) e.information(i, j) = r.get_double("a graph edge");
    e.loop_closure = r.get<std::uint8_t>("a graph edge") != 0;
    EAROL_CHECK(e.from >= 0 && e.to >= 0 && static_cast<std::size_t>(e.from) < n_kf &&
                    static_cast<std::size_t>(e.to) < n_kf,
                "map file " << file << ": graph edge " << k << " joins keyframes " << e.from
                            << " and " << e.to << " of " << n_kf);
  }
  EAROL_CHECK(r.at_end(), "map file " << file << " has trailing bytes after the pose graph");
  return map;
}

}  // namespace earol::lio
