// ROS 1 bags: earol writes what independent readers (librosbag with Debian's sensor_msgs,
// python3-rosbag) decode, reads back what it wrote, reads the PointCloud2 layouts of real
// drivers (written here with Debian's sensor_msgs types), survives truncation and names the
// topics a bag has when the configured ones are missing.
#include <geometry_msgs/PoseStamped.h>
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/PointCloud2.h>

#include <array>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "earol/io/mcap.hpp"
#include "earol/io/rosbag.hpp"

// The older livox_ros_driver CustomMsg (CustomPoint without `tag`), encoded by hand here.
namespace test_msgs {
struct OldLivoxMsg {
  std::vector<std::uint8_t> bytes;
};
}  // namespace test_msgs
namespace ros::message_traits {
template <>
struct MD5Sum<test_msgs::OldLivoxMsg> {
  static const char* value(const test_msgs::OldLivoxMsg&) {
    return "aa196d9cdf97226174bd64be4d696f75";
  }
};
template <>
struct DataType<test_msgs::OldLivoxMsg> {
  static const char* value(const test_msgs::OldLivoxMsg&) { return "livox_ros_driver/CustomMsg"; }
};
template <>
struct Definition<test_msgs::OldLivoxMsg> {
  static const char* value(const test_msgs::OldLivoxMsg&) { return ""; }
};
}  // namespace ros::message_traits
namespace ros::serialization {
template <>
struct Serializer<test_msgs::OldLivoxMsg> {
  template <typename Stream>
  static void write(Stream& s, const test_msgs::OldLivoxMsg& m) {
    std::memcpy(s.advance(m.bytes.size()), m.bytes.data(), m.bytes.size());
  }
  static std::uint32_t serializedLength(const test_msgs::OldLivoxMsg& m) {
    return static_cast<std::uint32_t>(m.bytes.size());
  }
};
}  // namespace ros::serialization

namespace {

using earol::ImuSample;
using earol::LidarPoint;
using earol::LidarScan;
using earol::io::BagSourceConfig;

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("earol_test_bag_" + name)).string();
}

constexpr double kT0 = 1700000000.25;  // a Unix epoch, as real recordings have

std::vector<ImuSample> make_imu(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 0.1);
  std::vector<ImuSample> out(n);
  for (int i = 0; i < n; ++i) {
    out[i].stamp_s = kT0 + 0.005 * i;
    out[i].gyro_imu = Eigen::Vector3d(g(rng), g(rng), g(rng));
    out[i].acc_imu = Eigen::Vector3d(g(rng), g(rng), earol::kGravity + g(rng));
  }
  return out;
}

std::vector<LidarScan> make_scans(int n, int points, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-20.0f, 20.0f);
  std::vector<LidarScan> out(n);
  for (int s = 0; s < n; ++s) {
    LidarScan& scan = out[s];
    scan.stamp_s = kT0 + 0.1 * s + 0.0005;
    scan.points.resize(points);
    for (int i = 0; i < points; ++i) {
      LidarPoint& p = scan.points[i];
      p.x = u(rng);
      p.y = u(rng);
      p.z = u(rng);
      p.intensity = static_cast<float>((i * 7 + s) % 256);
      p.time_offset_s = static_cast<float>(0.1 * i / points);  // whole ns after rounding below
      p.time_offset_s = static_cast<float>(std::llround(p.time_offset_s * 1e9) * 1e-9);
      p.line = static_cast<std::uint8_t>(i % 4);
      p.tag = static_cast<std::uint8_t>(0x10 | (i % 3));
    }
    scan.duration_s = scan.points.back().time_offset_s;
  }
  return out;
}

struct Recording {
  std::vector<ImuSample> imu;
  std::vector<LidarScan> scans;
  std::vector<earol::io::TumPose> poses;
};

Recording write_recording(const std::string& path, bool acc_in_g, int scans = 5,
                          int points = 2000) {
  Recording rec;
  rec.imu = make_imu(20 * scans, 1);
  rec.scans = make_scans(scans, points, 2);
  earol::io::BagWriter bag(path);
  for (int s = 0; s < scans; ++s) {
    for (int k = 0; k < 20; ++k) bag.write_imu("/livox/imu", rec.imu[20 * s + k], acc_in_g);
    bag.write_livox("/livox/lidar", rec.scans[s]);
    earol::io::TumPose p;
    p.stamp_s = rec.scans[s].stamp_s;
    p.T = Eigen::Translation3d(s, 2.0 * s, 0.5) *
          Eigen::AngleAxisd(0.1 * s, Eigen::Vector3d(1, 2, 3).normalized());
    rec.poses.push_back(p);
    bag.write_pose("/ground_truth", p.stamp_s, p.T);
  }
  bag.close();
  return rec;
}

struct ReadBack {
  std::vector<ImuSample> imu;
  std::vector<LidarScan> scans;
  earol::io::BagReadReport report;
};

ReadBack read_back(const std::string& path, const BagSourceConfig& cfg = {}) {
  ReadBack out;
  out.report = earol::io::read_bag(
      path, cfg, [&](const ImuSample& s) { out.imu.push_back(s); },
      [&](const LidarScan& s) { out.scans.push_back(s); });
  return out;
}

void expect_same_scan(const LidarScan& a, const LidarScan& b) {
  EXPECT_NEAR(a.stamp_s, b.stamp_s, 1e-6);
  ASSERT_EQ(a.points.size(), b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    const LidarPoint& p = a.points[i];
    const LidarPoint& q = b.points[i];
    EXPECT_EQ(p.x, q.x);
    EXPECT_EQ(p.y, q.y);
    EXPECT_EQ(p.z, q.z);
    EXPECT_EQ(p.intensity, q.intensity);
    EXPECT_NEAR(p.time_offset_s, q.time_offset_s, 1e-9);
    EXPECT_EQ(p.line, q.line);
    EXPECT_EQ(p.tag, q.tag);
  }
}

TEST(Rosbag, RoundTripGivesBackTheSamplesInBothAccelerationUnits) {
  for (bool in_g : {false, true}) {
    const std::string path = temp_path(in_g ? "rt_g.bag" : "rt_ms2.bag");
    const Recording rec = write_recording(path, in_g);
    const ReadBack back = read_back(path);  // kAuto must find the unit
    EXPECT_EQ(back.report.acc_in_g, in_g);
    EXPECT_FALSE(back.report.truncated) << back.report.stop_reason;
    EXPECT_EQ(back.report.skipped_messages, 0u);
    EXPECT_EQ(back.report.lidar_type, "livox_ros_driver2/CustomMsg");
    ASSERT_EQ(back.imu.size(), rec.imu.size());
    for (std::size_t i = 0; i < rec.imu.size(); ++i) {
      EXPECT_NEAR(back.imu[i].stamp_s, rec.imu[i].stamp_s, 1e-6);
      EXPECT_EQ(back.imu[i].gyro_imu, rec.imu[i].gyro_imu);
      EXPECT_LT((back.imu[i].acc_imu - rec.imu[i].acc_imu).norm(), 1e-12);
    }
    ASSERT_EQ(back.scans.size(), rec.scans.size());
    for (std::size_t s = 0; s < rec.scans.size(); ++s)
      expect_same_scan(back.scans[s], rec.scans[s]);
    EXPECT_NEAR(back.scans[0].duration_s, rec.scans[0].duration_s, 1e-9);

    const auto poses = earol::io::read_bag_poses(path, "/ground_truth");
    ASSERT_EQ(poses.size(), rec.poses.size());
    for (std::size_t i = 0; i < poses.size(); ++i) {
      EXPECT_NEAR(poses[i].stamp_s, rec.poses[i].stamp_s, 1e-6);
      EXPECT_LT((poses[i].T.matrix() - rec.poses[i].T.matrix()).norm(), 1e-12);
    }
  }
}

TEST(Rosbag, SameCallsGiveTheSameBytes) {
  const std::string a = temp_path("det_a.bag"), b = temp_path("det_b.bag");
  write_recording(a, true, 3, 500);
  write_recording(b, true, 3, 500);
  std::ifstream fa(a, std::ios::binary), fb(b, std::ios::binary);
  const std::string sa((std::istreambuf_iterator<char>(fa)), {});
  const std::string sb((std::istreambuf_iterator<char>(fb)), {});
  EXPECT_FALSE(sa.empty());
  EXPECT_TRUE(sa == sb);
}

TEST(Rosbag, DebianSensorMsgsDecodeWhatEarolWrites) {
  // librosbag instantiating Debian's generated sensor_msgs/geometry_msgs types is a second
  // decoder of the same bytes (it checks the MD5 and deserializes field by field).
  const std::string path = temp_path("debian.bag");
  const Recording rec = write_recording(path, true, 2, 100);
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  std::size_t imu = 0, pose = 0;
  for (const rosbag::MessageInstance& m : rosbag::View(bag)) {
    if (auto msg = m.instantiate<sensor_msgs::Imu>()) {
      EXPECT_NEAR(msg->linear_acceleration.z, rec.imu[imu].acc_imu.z() / earol::kGravity, 1e-15);
      EXPECT_EQ(msg->angular_velocity.x, rec.imu[imu].gyro_imu.x());
      EXPECT_EQ(msg->header.frame_id, "livox_frame");
      EXPECT_EQ(msg->header.seq, imu);
      EXPECT_NEAR(msg->header.stamp.toSec(), rec.imu[imu].stamp_s, 1e-6);
      ++imu;
    } else if (auto p = m.instantiate<geometry_msgs::PoseStamped>()) {
      EXPECT_NEAR(p->pose.position.y, rec.poses[pose].T.translation().y(), 1e-15);
      EXPECT_EQ(p->header.frame_id, "world");
      ++pose;
    }
  }
  EXPECT_EQ(imu, rec.imu.size());
  EXPECT_EQ(pose, rec.poses.size());
}

std::string run_command(const std::string& cmd) {
  std::string out;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe)) out += buf.data();
  pclose(pipe);
  return out;
}

TEST(Rosbag, Python3RosbagReadsTopicsTypesCountsAndLivoxFields) {
  if (!std::filesystem::exists("/usr/bin/python3")) GTEST_SKIP() << "/usr/bin/python3 absent";
  const std::string path = temp_path("python.bag");
  const Recording rec = write_recording(path, true, 4, 300);
  const std::string script = temp_path("read_bag.py");
  std::ofstream(script) << R"(import sys, rosbag
bag = rosbag.Bag(sys.argv[1])
info = bag.get_type_and_topic_info()
for topic, t in sorted(info.topics.items()):
    print('topic', topic, t.msg_type, t.message_count)
for topic, msg, t in bag.read_messages(topics=['/livox/lidar']):
    p = msg.points[1]
    print('livox', msg.timebase, msg.point_num, len(msg.points), msg.header.stamp.to_nsec(),
          p.offset_time, repr(p.x), p.reflectivity, p.tag, p.line)
    break
for topic, msg, t in bag.read_messages(topics=['/livox/imu']):
    print('imu', repr(msg.linear_acceleration.z), msg.header.frame_id)
    break
)";
  const std::string out = run_command("/usr/bin/python3 " + script + " " + path + " 2>&1");
  EXPECT_NE(out.find("topic /ground_truth geometry_msgs/PoseStamped 4\n"), std::string::npos)
      << out;
  EXPECT_NE(out.find("topic /livox/imu sensor_msgs/Imu 80\n"), std::string::npos) << out;
  EXPECT_NE(out.find("topic /livox/lidar livox_ros_driver2/CustomMsg 4\n"), std::string::npos)
      << out;
  const LidarScan& s = rec.scans[0];
  const LidarPoint& p = s.points[1];
  const std::int64_t stamp_ns = earol::ns_from_seconds(s.stamp_s);
  // Field by field; x is Python's repr of the float32 widened to double.
  const auto pos = out.find("livox ");
  ASSERT_NE(pos, std::string::npos) << out;
  long long timebase = 0, header_ns = 0, offset = 0;
  unsigned point_num = 0, len = 0;
  double x = 0.0;
  int refl = 0, tag = 0, line = 0;
  ASSERT_EQ(std::sscanf(out.c_str() + pos, "livox %lld %u %u %lld %lld %lf %d %d %d", &timebase,
                        &point_num, &len, &header_ns, &offset, &x, &refl, &tag, &line),
            9)
      << out;
  EXPECT_EQ(timebase, stamp_ns);
  EXPECT_EQ(header_ns, stamp_ns);
  EXPECT_EQ(point_num, 300u);
  EXPECT_EQ(len, 300u);
  EXPECT_EQ(offset, std::llround(p.time_offset_s * 1e9));
  EXPECT_EQ(static_cast<float>(x), p.x);
  EXPECT_EQ(refl, static_cast<int>(p.intensity));
  EXPECT_EQ(tag, p.tag);
  EXPECT_EQ(line, p.line);
  const auto ipos = out.find("\nimu ");
  ASSERT_NE(ipos, std::string::npos) << out;
  double acc_z = 0.0;
  ASSERT_EQ(std::sscanf(out.c_str() + ipos + 1, "imu %lf", &acc_z), 1);
  EXPECT_DOUBLE_EQ(acc_z, rec.imu[0].acc_imu.z() / earol::kGravity);
  EXPECT_NE(out.find("livox_frame"), std::string::npos);

  const auto topics = earol::io::bag_topics(path);
  ASSERT_EQ(topics.size(), 3u);
  EXPECT_EQ(topics[1], std::make_pair(std::string("/livox/imu"), std::string("sensor_msgs/Imu")));
}

// ---- PointCloud2 layouts of real drivers, written with Debian's sensor_msgs ----------------

struct FieldSpec {
  const char* name;
  std::uint32_t offset;
  std::uint8_t datatype;
};

sensor_msgs::PointCloud2 make_cloud(double stamp_s, const std::vector<FieldSpec>& fields,
                                    std::uint32_t point_step, std::uint32_t n) {
  sensor_msgs::PointCloud2 c;
  c.header.stamp.fromSec(stamp_s);
  c.header.frame_id = "lidar";
  c.height = 1;
  c.width = n;
  for (const FieldSpec& f : fields) {
    sensor_msgs::PointField pf;
    pf.name = f.name;
    pf.offset = f.offset;
    pf.datatype = f.datatype;
    pf.count = 1;
    c.fields.push_back(pf);
  }
  c.is_bigendian = false;
  c.point_step = point_step;
  c.row_step = point_step * n;
  c.data.assign(static_cast<std::size_t>(point_step) * n, 0);
  c.is_dense = true;
  return c;
}

template <typename T>
void put(sensor_msgs::PointCloud2& c, std::uint32_t i, std::uint32_t offset, T v) {
  std::memcpy(c.data.data() + i * c.point_step + offset, &v, sizeof(T));
}

sensor_msgs::Imu make_ros_imu(double stamp_s) {
  sensor_msgs::Imu m;
  m.header.stamp.fromSec(stamp_s);
  m.linear_acceleration.z = earol::kGravity;
  return m;
}

// The driver writes point i at header + rel_time(i); earol must report the earliest point as
// the scan stamp and offsets from it.
double rel_time(std::uint32_t i, double first) { return first + 1e-4 * i; }

void write_cloud_bag(const std::string& path, const sensor_msgs::PointCloud2& cloud) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  for (int k = 0; k < 30; ++k) {
    bag.write("/imu", ros::Time(kT0 - 0.05 + 0.005 * k), make_ros_imu(kT0 - 0.05 + 0.005 * k));
  }
  bag.write("/points", cloud.header.stamp, cloud);
  bag.close();
}

void check_cloud(const std::string& path, double first_rel, bool with_line,
                 const BagSourceConfig& base = {}) {
  BagSourceConfig cfg = base;
  cfg.lidar_topic = "/points";
  cfg.imu_topic = "/imu";
  const ReadBack back = read_back(path, cfg);
  EXPECT_FALSE(back.report.acc_in_g);
  EXPECT_EQ(back.report.lidar_type, "sensor_msgs/PointCloud2");
  ASSERT_EQ(back.scans.size(), 1u);
  const LidarScan& s = back.scans[0];
  ASSERT_EQ(s.points.size(), 100u);
  EXPECT_NEAR(s.stamp_s, kT0 + first_rel + cfg.lidar_time_offset_s, 2e-6);
  EXPECT_NEAR(s.duration_s, 99e-4, 1e-6);
  for (std::uint32_t i = 0; i < 100; ++i) {
    EXPECT_EQ(s.points[i].x, 0.5f * i);
    EXPECT_EQ(s.points[i].y, -1.0f);
    EXPECT_EQ(s.points[i].z, 2.0f);
    EXPECT_EQ(s.points[i].intensity, static_cast<float>(i % 50));
    EXPECT_NEAR(s.points[i].time_offset_s, 1e-4 * i, 1e-6);
    if (with_line) {
      EXPECT_EQ(s.points[i].line, i % 16);
    }
  }
  EXPECT_EQ(back.imu.size(), 30u);
}

TEST(Rosbag, OusterPointCloud2WithNanosecondT) {
  // ouster_ros: x y z f32, intensity f32 @16, t u32 @20 (ns after the header), reflectivity
  // u16 @24, ring u16 @26 (point_step 48 with padding).
  auto c = make_cloud(kT0,
                      {{"x", 0, 7},
                       {"y", 4, 7},
                       {"z", 8, 7},
                       {"intensity", 16, 7},
                       {"t", 20, 6},
                       {"reflectivity", 24, 4},
                       {"ring", 26, 4}},
                      48, 100);
  for (std::uint32_t i = 0; i < 100; ++i) {
    put(c, i, 0, 0.5f * i);
    put(c, i, 4, -1.0f);
    put(c, i, 8, 2.0f);
    put(c, i, 16, static_cast<float>(i % 50));
    put(c, i, 20, static_cast<std::uint32_t>(std::llround(rel_time(i, 0.0) * 1e9)));
    put(c, i, 26, static_cast<std::uint16_t>(i % 16));
  }
  const std::string path = temp_path("ouster.bag");
  write_cloud_bag(path, c);
  check_cloud(path, 0.0, true);
}

TEST(Rosbag, VelodynePointCloud2WithRelativeSecondsIncludingNegative) {
  // velodyne_pointcloud: x y z intensity f32, ring u16 @16, time f32 @18 (s relative to the
  // header, negative when the stamp is the last packet's).
  auto c = make_cloud(kT0,
                      {{"x", 0, 7},
                       {"y", 4, 7},
                       {"z", 8, 7},
                       {"intensity", 12, 7},
                       {"ring", 16, 4},
                       {"time", 18, 7}},
                      22, 100);
  for (std::uint32_t i = 0; i < 100; ++i) {
    put(c, i, 0, 0.5f * i);
    put(c, i, 4, -1.0f);
    put(c, i, 8, 2.0f);
    put(c, i, 12, static_cast<float>(i % 50));
    put(c, i, 16, static_cast<std::uint16_t>(i % 16));
    put(c, i, 18, static_cast<float>(rel_time(i, -0.05)));
  }
  const std::string path = temp_path("velodyne.bag");
  write_cloud_bag(path, c);
  BagSourceConfig cfg;
  cfg.lidar_time_offset_s = 0.002;
  check_cloud(path, -0.05, true, cfg);
}

TEST(Rosbag, LivoxPointCloud2WithAbsoluteNanosecondTimestamp) {
  // livox_ros_driver2 PointXYZRTLT: x y z intensity f32, tag u8 @16, line u8 @17,
  // timestamp f64 @18 (absolute ns).
  auto c = make_cloud(kT0,
                      {{"x", 0, 7},
                       {"y", 4, 7},
                       {"z", 8, 7},
                       {"intensity", 12, 7},
                       {"tag", 16, 2},
                       {"line", 17, 2},
                       {"timestamp", 18, 8}},
                      26, 100);
  for (std::uint32_t i = 0; i < 100; ++i) {
    put(c, i, 0, 0.5f * i);
    put(c, i, 4, -1.0f);
    put(c, i, 8, 2.0f);
    put(c, i, 12, static_cast<float>(i % 50));
    put(c, i, 17, static_cast<std::uint8_t>(i % 16));
    put(c, i, 18, (kT0 + rel_time(i, 0.001)) * 1e9);
  }
  const std::string path = temp_path("livox_pc2.bag");
  write_cloud_bag(path, c);
  check_cloud(path, 0.001, true);
}

TEST(Rosbag, CloudWithoutPointTimeIsAnErrorUnlessAllowed) {
  auto c = make_cloud(kT0, {{"x", 0, 7}, {"y", 4, 7}, {"z", 8, 7}, {"intensity", 12, 7}}, 16, 100);
  const std::string path = temp_path("no_time.bag");
  write_cloud_bag(path, c);
  BagSourceConfig cfg;
  cfg.lidar_topic = "/points";
  cfg.imu_topic = "/imu";
  try {
    read_back(path, cfg);
    ADD_FAILURE() << "expected an error";
  } catch (const earol::Error& e) {
    EXPECT_NE(std::string(e.what()).find("no per-point time"), std::string::npos) << e.what();
  }
  cfg.require_point_time = false;
  const ReadBack back = read_back(path, cfg);
  ASSERT_EQ(back.scans.size(), 1u);
  EXPECT_EQ(back.scans[0].points.size(), 100u);
  EXPECT_EQ(back.scans[0].duration_s, 0.0);
}

// CustomMsg tag bits 4–5: FAST-LIO keeps 00 and 01 and drops 10 and 11; so does the reader by
// default, in ROS 1 bags and MCAP (CDR) alike, and keeps every point when the filter is off.
TEST(Rosbag, LivoxNoiseTagsAreFilteredAsFastLioDoesUnlessTurnedOff) {
  std::vector<ImuSample> imu = make_imu(60, 1);
  std::vector<LidarScan> scans = make_scans(3, 400, 2);
  std::size_t keep = 0, drop = 0;
  for (LidarScan& scan : scans) {
    for (std::size_t i = 0; i < scan.points.size(); ++i) {
      // All four values of bits 4–5, with low bits set too (confidence flags).
      const int bits45 = static_cast<int>((i * 7) % 4);
      scan.points[i].tag = static_cast<std::uint8_t>((bits45 << 4) | (i % 4));
      (bits45 <= 1 ? keep : drop) += 1;
    }
  }
  const std::string ros1 = temp_path("tags.bag"), mcap = temp_path("tags.mcap");
  {
    earol::io::BagWriter bag(ros1);
    earol::io::McapWriter m(mcap);
    for (int s = 0; s < 3; ++s) {
      for (int k = 0; k < 20; ++k) {
        bag.write_imu("/livox/imu", imu[20 * s + k], true);
        m.write_imu("/livox/imu", imu[20 * s + k], true);
      }
      bag.write_livox("/livox/lidar", scans[s]);
      m.write_livox("/livox/lidar", scans[s]);
    }
    bag.close();
    m.close();
  }
  for (const std::string& path : {ros1, mcap}) {
    SCOPED_TRACE(path);
    const ReadBack filtered = read_back(path);
    std::size_t points = 0;
    for (const LidarScan& scan : filtered.scans) {
      points += scan.points.size();
      for (const LidarPoint& p : scan.points) EXPECT_LT(p.tag & 0x30, 0x20) << int(p.tag);
    }
    EXPECT_EQ(points, keep);
    EXPECT_EQ(filtered.report.tag_filtered_points, drop);
    BagSourceConfig off;
    off.livox_tag_filter = false;
    const ReadBack all = read_back(path, off);
    ASSERT_EQ(all.scans.size(), scans.size());
    for (std::size_t s = 0; s < scans.size(); ++s) expect_same_scan(all.scans[s], scans[s]);
    EXPECT_EQ(all.report.tag_filtered_points, 0u);
  }
}

TEST(Rosbag, OlderCustomMsgWithoutTagIsRead) {
  // livox_ros_driver CustomPoint without tag: 18 bytes per point.
  std::vector<std::uint8_t> b;
  auto put_bytes = [&](const void* p, std::size_t n) {
    const auto* c = static_cast<const std::uint8_t*>(p);
    b.insert(b.end(), c, c + n);
  };
  auto put_u32 = [&](std::uint32_t v) { put_bytes(&v, 4); };
  const std::int64_t ns = earol::ns_from_seconds(kT0);
  put_u32(0);
  put_u32(static_cast<std::uint32_t>(ns / 1000000000));
  put_u32(static_cast<std::uint32_t>(ns % 1000000000));
  put_u32(5);
  put_bytes("frame", 5);
  const std::uint64_t timebase = static_cast<std::uint64_t>(ns);
  put_bytes(&timebase, 8);
  put_u32(3);
  b.insert(b.end(), 4, 0);  // lidar_id + rsvd
  put_u32(3);
  for (std::uint32_t i = 0; i < 3; ++i) {
    put_u32(1000000 * i);
    const float xyz[3] = {1.0f + i, 2.0f, 3.0f};
    put_bytes(xyz, 12);
    b.push_back(static_cast<std::uint8_t>(100 + i));  // reflectivity
    b.push_back(static_cast<std::uint8_t>(i));        // line
  }
  const std::string path = temp_path("old_livox.bag");
  {
    rosbag::Bag bag(path, rosbag::bagmode::Write);
    for (int k = 0; k < 30; ++k) {
      sensor_msgs::Imu imu = make_ros_imu(kT0 + 0.005 * k);
      imu.linear_acceleration.z = 1.0;  // in g
      bag.write("/livox/imu", imu.header.stamp, imu);
    }
    bag.write("/livox/lidar", ros::Time(kT0), test_msgs::OldLivoxMsg{b});
    bag.close();
  }
  const ReadBack back = read_back(path);
  EXPECT_TRUE(back.report.acc_in_g);
  ASSERT_EQ(back.imu.size(), 30u);
  EXPECT_NEAR(back.imu[0].acc_imu.z(), earol::kGravity, 1e-12);
  ASSERT_EQ(back.scans.size(), 1u);
  ASSERT_EQ(back.scans[0].points.size(), 3u);
  EXPECT_EQ(back.scans[0].points[2].x, 3.0f);
  EXPECT_EQ(back.scans[0].points[2].intensity, 102.0f);
  EXPECT_EQ(back.scans[0].points[2].line, 2);
  EXPECT_EQ(back.scans[0].points[2].tag, 0);
  EXPECT_NEAR(back.scans[0].points[2].time_offset_s, 0.002, 1e-9);
  EXPECT_NEAR(back.scans[0].duration_s, 0.002, 1e-9);
}

// ---- damaged and unexpected bags ------------------------------------------------------------

TEST(Rosbag, TruncatedBagDeliversAPrefixAndSaysWhereItStopped) {
  const std::string full = temp_path("full.bag");
  // 20,000-point scans (~380 kB each) span many 768 kB chunks.
  const Recording rec = write_recording(full, true, 12, 20000);
  const ReadBack complete = read_back(full);
  ASSERT_EQ(complete.scans.size(), 12u);
  for (double fraction : {0.5, 0.83}) {
    const std::string cut = temp_path("cut.bag");
    std::filesystem::copy_file(full, cut, std::filesystem::copy_options::overwrite_existing);
    std::filesystem::resize_file(
        cut, static_cast<std::uintmax_t>(fraction * std::filesystem::file_size(full)));
    ReadBack part;
    ASSERT_NO_THROW(part = read_back(cut));
    EXPECT_TRUE(part.report.truncated);
    EXPECT_FALSE(part.report.stop_reason.empty());
    EXPECT_NE(part.report.stop_reason.find("byte"), std::string::npos) << part.report.stop_reason;
    EXPECT_GT(part.scans.size(), 2u) << part.report.stop_reason;
    EXPECT_LT(part.scans.size(), 12u);
    EXPECT_GT(part.imu.size(), 20u);
    // What was read is exactly the beginning of the recording.
    for (std::size_t s = 0; s < part.scans.size(); ++s)
      expect_same_scan(part.scans[s], rec.scans[s]);
    for (std::size_t i = 0; i < part.imu.size(); ++i) {
      EXPECT_LT((part.imu[i].acc_imu - rec.imu[i].acc_imu).norm(), 1e-12);
    }
    EXPECT_TRUE(part.report.acc_in_g);
    EXPECT_EQ(earol::io::bag_topics(cut).size(), 3u);
  }
}

TEST(Rosbag, UnindexedBagIsReadSequentiallyToTheEnd) {
  // A recorder that dies before close() leaves index_pos = 0 in the bag header record.
  const std::string path = temp_path("unindexed.bag");
  const Recording rec = write_recording(path, false, 6, 20000);
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    std::string head(4096, '\0');
    f.read(head.data(), static_cast<std::streamsize>(head.size()));
    const auto at = head.find("index_pos=");
    ASSERT_NE(at, std::string::npos);
    f.clear();
    f.seekp(static_cast<std::streamoff>(at + 10));
    const std::uint64_t zero = 0;
    f.write(reinterpret_cast<const char*>(&zero), 8);
  }
  const ReadBack back = read_back(path);
  EXPECT_TRUE(back.report.truncated);
  EXPECT_NE(back.report.stop_reason.find("not indexed"), std::string::npos)
      << back.report.stop_reason;
  ASSERT_EQ(back.scans.size(), rec.scans.size());
  ASSERT_EQ(back.imu.size(), rec.imu.size());
  for (std::size_t s = 0; s < rec.scans.size(); ++s) expect_same_scan(back.scans[s], rec.scans[s]);
  EXPECT_EQ(earol::io::read_bag_poses(path, "/ground_truth").size(), rec.poses.size());
}

TEST(Rosbag, MissingTopicsAreAnErrorListingTheTopicsTheBagHas) {
  const std::string path = temp_path("topics.bag");
  write_recording(path, false, 1, 10);
  BagSourceConfig cfg;
  cfg.lidar_topic = "/velodyne_points";
  try {
    read_back(path, cfg);
    ADD_FAILURE() << "expected an error";
  } catch (const earol::Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("'/velodyne_points'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("/livox/lidar (livox_ros_driver2/CustomMsg)"), std::string::npos) << msg;
    EXPECT_NE(msg.find("/livox/imu (sensor_msgs/Imu)"), std::string::npos) << msg;
    EXPECT_NE(msg.find("/ground_truth"), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line";
  }
  cfg.lidar_topic = "/ground_truth";  // wrong type
  EXPECT_THROW(read_back(path, cfg), earol::Error);
  EXPECT_THROW(earol::io::read_bag_poses(path, "/livox/imu"), earol::Error);
  EXPECT_THROW(read_back(temp_path("no_such.bag")), earol::Error);
  const std::string text = temp_path("not_a_bag.bag");
  std::ofstream(text) << "hello\n";
  EXPECT_THROW(read_back(text), earol::Error);
  BagSourceConfig same;
  same.imu_topic = same.lidar_topic;
  EXPECT_THROW(same.validate(), earol::Error);
}

TEST(Rosbag, WriterRejectsBadInput) {
  earol::io::BagWriter bag(temp_path("bad_input.bag"));
  ImuSample s;
  s.stamp_s = -1.0;
  EXPECT_THROW(bag.write_imu("/imu", s, false), earol::Error);
  s.stamp_s = 1.0;
  s.acc_imu.x() = std::nan("");
  EXPECT_THROW(bag.write_imu("/imu", s, false), earol::Error);
  LidarScan scan;
  scan.stamp_s = 1.0;
  scan.points.resize(1);
  scan.points[0].time_offset_s = -0.1f;
  EXPECT_THROW(bag.write_livox("/livox/lidar", scan), earol::Error);
  EXPECT_THROW(bag.write_pose("no_slash", 1.0, Eigen::Isometry3d::Identity()), earol::Error);
  bag.close();
  EXPECT_THROW(bag.write_pose("/gt", 1.0, Eigen::Isometry3d::Identity()), earol::Error);
  EXPECT_THROW(earol::io::BagWriter("/nonexistent_dir/x.bag"), earol::Error);
}

}  // namespace
