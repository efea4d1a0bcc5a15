#pragma once
/// \file
/// Private to earol::io: the BagReader of each storage format, opened by open_bag()
/// (bag_reader.cpp) after detect_bag_format() has told the format by content.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "earol/io/bag_reader.hpp"

namespace earol::io::detail {

/// ROS 1 bag through librosbag's index, or a sequential chunk scan when there is none
/// (rosbag.cpp). Throws in a build without librosbag.
std::unique_ptr<BagReader> open_ros1_bag(const std::string& path);
/// MCAP, read record by record from the start (mcap_reader.cpp).
std::unique_ptr<BagReader> open_mcap_bag(const std::string& path);
/// rosbag2 SQLite storage file (ros2_bag.cpp).
std::unique_ptr<BagReader> open_sqlite_bag(const std::string& path);
/// A rosbag2 folder: its storage files in metadata.yaml order (ros2_bag.cpp).
std::unique_ptr<BagReader> open_ros2_folder(const std::string& dir);
/// The storage files of a rosbag2 folder and their format (ros2_bag.cpp).
struct Ros2Folder {
  BagFormat format = BagFormat::kMcap;
  std::vector<std::string> files;
};
Ros2Folder inspect_ros2_folder(const std::string& dir);

/// Several storage files of one recording (a split rosbag2 bag, MCAP files of a folder) read
/// one after another, each through its own reader (bag_reader.cpp). `unopened`: why the
/// storage file after the last part could not be opened (empty: all could); reading then ends
/// there as for a truncated file.
std::unique_ptr<BagReader> concatenate_bags(BagFormat format,
                                            std::vector<std::unique_ptr<BagReader>> parts,
                                            std::vector<std::string> names,
                                            std::string unopened = {});

}  // namespace earol::io::detail
