#pragma once
/// \file
/// A mapped site on disk (issue 21): the keyframes with their descriptors, the points of the
/// matching map (with their view directions) and the pose graph, in one versioned binary file
/// `DIR/earol_map.bin`, so that a later flight can load the site and relocalize in it.
///
/// Layout (host byte order: little-endian on x86-64 and ARM64): the magic "EAROLMAP", the
/// format version (uint32), then the descriptor parameters, the keyframes, the map points and
/// views, the graph edges, each section preceded by its element count. A file of another version, a
/// foreign file, or a truncated one is refused with an earol::Error naming the file and what is
/// wrong; nothing is half-loaded.

#include <string>
#include <vector>

#include "earol/lio/keyframe_db.hpp"
#include "earol/lio/pose_graph.hpp"
#include "earol/lio/relocalizer.hpp"

namespace earol::lio {

/// The version this build writes and reads.
inline constexpr unsigned kMapFormatVersion = 1;

/// Everything a site map holds.
struct SiteMap {
  SphericalHarmonicConfig sh;  ///< the descriptors' parameters (a query must use the same)
  ScanContextConfig scan_context;
  KeyframeDatabase keyframes;
  std::vector<Vec3> points_world;  ///< matching-map points [m]
  std::vector<Vec3> views_world;   ///< their view directions (unit), or empty
  std::vector<PoseGraphEdge> edges;
};

/// Writes `DIR/earol_map.bin` (DIR is created if missing). Throws earol::Error when it
/// cannot write, or when views_world is neither empty nor as long as points_world.
void save_site_map(const std::string& dir, const SiteMap& map);

/// Reads `DIR/earol_map.bin`. Throws earol::Error naming the file for a missing file, a
/// foreign file, another format version ("format version N, this build reads 1") and a
/// truncated or inconsistent file.
SiteMap load_site_map(const std::string& dir);

}  // namespace earol::lio
