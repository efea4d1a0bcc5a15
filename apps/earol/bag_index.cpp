#include "bag_index.hpp"

#include <exception>

#ifdef EAROL_HAVE_ROSBAG
#include <rosbag/bag.h>
#include <rosbag/view.h>
#endif

namespace earol::app {

std::optional<std::size_t> indexed_message_count(const std::string& path,
                                                 const std::vector<std::string>& topics) {
#ifdef EAROL_HAVE_ROSBAG
  try {
    rosbag::Bag bag;
    bag.open(path, rosbag::bagmode::Read);
    rosbag::View view(bag, rosbag::TopicQuery(topics));
    return static_cast<std::size_t>(view.size());
  } catch (const std::exception&) {
    return std::nullopt;
  }
#else
  (void)path;
  (void)topics;
  return std::nullopt;
#endif
}

}  // namespace earol::app
