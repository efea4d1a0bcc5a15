#pragma once
/// \file
/// Convenience header: all of earol::core.

#include "earol/core/control_command.hpp"
#include "earol/core/distance_field.hpp"
#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "earol/core/odometry_state.hpp"
#include "earol/core/platform.hpp"
#include "earol/core/se3.hpp"
#include "earol/core/sensor_data.hpp"
#include "earol/core/so3.hpp"
#include "earol/core/target_estimate.hpp"
#include "earol/core/time.hpp"
#include "earol/core/trajectory.hpp"
#include "earol/core/version.hpp"
