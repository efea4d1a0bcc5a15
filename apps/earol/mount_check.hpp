#pragma once
/// \file
/// The LiDAR mount told by gravity at rest: the MID360's IMU sits in the LiDAR housing, so the
/// accelerometer at rest on roughly level ground says whether the sensor is upright or tilted
/// (upside down and pitched 20°, docs/paper-notes.md). `earol lio` refuses a --mount (or platform
/// file) that the recording contradicts.

#include <string>
#include <vector>

#include "earol/core/platform.hpp"
#include "earol/core/sensor_data.hpp"

namespace earol::app {

struct MountCheck {
  bool conclusive = false;   ///< at rest and one mount within 45° of the measured gravity
  std::string detected;      ///< "tilted" | "upright" ("" when not conclusive)
  std::string note;          ///< why not conclusive, or the angles
  double angle_tilted_deg = 0.0;   ///< measured up direction vs. a level tilted mount's
  double angle_upright_deg = 0.0;  ///< ... vs. a level upright mount's
  int samples = 0;
};

/// Gravity check over `samples` (IMU frame, m/s²; the first second of a recording): at rest
/// when every |ω| < 0.1 rad/s and every |a| is within 10 % of 1 g.
MountCheck check_mount_at_rest(const std::vector<ImuSample>& samples, const VehicleConfig& vehicle);

/// Throws earol::Error when `check` is conclusive and contradicts `mount`, naming both angles
/// and the --mount to pass.
void refuse_contradicting_mount(const MountCheck& check, LidarMount mount);

}  // namespace earol::app
