#pragma once
/// \file
/// What a ROS 1 bag's index says before it is read: how many messages `earol lio` is about
/// to go through, for a progress line by message index. librosbag stays in bag_index.cpp.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace earol::app {

/// Number of messages on `topics` according to the bag's index; nullopt when that is unknown
/// (no bag support in this build, an unindexed, truncated or unreadable bag: io::read_bag()
/// then reads what it can and reports why). Never throws.
std::optional<std::size_t> indexed_message_count(const std::string& path,
                                                 const std::vector<std::string>& topics);

}  // namespace earol::app
