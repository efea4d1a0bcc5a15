#pragma once
/// \file
/// The ground vehicles that belong to built-in worlds (docs/design.md: outdoor's moving ring).

#include <optional>
#include <string>

#include "earol/sim/target.hpp"

namespace earol::sim {

/// The moving ring of a built-in world (`World::builtin(name)` adds it to the world), or
/// nullopt for worlds without one.
std::optional<GroundTarget> builtin_moving_target(const std::string& world_name);

}  // namespace earol::sim
