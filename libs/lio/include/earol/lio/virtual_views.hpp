#pragma once
/// \file
/// Keyframes rendered from the map (issue 21): what the sensor would see from a keyframe's
/// position at other headings. A tilted MID360 sees far only ahead, so a restart at a heading
/// the mapping flight never had sees other content than every keyframe taken along the path;
/// with views of the map around each keyframe position at `headings` evenly spaced headings,
/// a restart at any heading has a database entry that saw what it sees.
///
/// Rendering (per position): the map points within `max_range_m` are projected into a
/// spherical depth buffer around the sensor (azimuth × elevation bins of `bin_deg`); each
/// point is splatted over the angular footprint of its surface patch (`point_spacing_m` at
/// its range), so that the gaps between the points of a near surface do not let the surfaces
/// behind it through. The nearest point of every bin that is not behind the splatted depth
/// by more than `occlusion_margin_m` is seen. Per heading, the field of view keeps the seen
/// points it covers, given as a callable with the signature of
/// yaw::MountVisibility::is_visible (the mount model lives there; earol::lio does not depend
/// on earol::yaw), for level flight.

#include <Eigen/Geometry>
#include <functional>
#include <vector>

#include "earol/lio/keyframe_db.hpp"
#include "earol/lio/relocalizer.hpp"

namespace earol::lio {

/// Parameters of the rendered views.
struct VirtualViewConfig {
  int headings = 8;                 ///< evenly spaced headings per position (0 = none)
  double max_range_m = 40.0;        ///< map points farther from the sensor are not rendered [m]
  double bin_deg = 0.5;             ///< depth-buffer bin (azimuth and elevation) [deg]
  double point_spacing_m = 0.1;     ///< spacing of the map's points on a surface [m]
  double occlusion_margin_m = 0.3;  ///< a point this far behind the depth is still seen [m]
  int max_splat_bins = 6;           ///< largest splat half-width [bins]
  double sensor_height_m = 0.0;     ///< the sensor above the body origin (level) [m]

  /// Throws earol::Error naming the offending field.
  void validate() const;
};

/// The map points (world frame) a sensor at `p_world_sensor` sees, occlusion applied, in the
/// world frame; no field of view applied (every direction).
std::vector<Vec3> render_visible_points(const std::vector<Vec3>& map_points_world,
                                        const Vec3& p_world_sensor,
                                        const VirtualViewConfig& config);

/// Keyframes rendered from `map_points_world` at each of `positions_world` (body origins)
/// and `config.headings` headings ψ_k = −π + 2πk/headings: level poses T_world_body =
/// (R_z(ψ_k), p), their clouds the seen points inside `fov` at ψ_k, descriptors as
/// make_keyframe. Throws earol::Error for an empty `fov` or an invalid config.
std::vector<Keyframe> render_virtual_keyframes(const std::vector<Vec3>& map_points_world,
                                               const std::vector<Vec3>& positions_world,
                                               const FieldOfView& fov,
                                               const VirtualViewConfig& config,
                                               const RelocalizerConfig& reloc_config);

}  // namespace earol::lio
