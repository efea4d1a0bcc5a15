#pragma once
/// \file
/// Small numeric constants and helpers shared by every module.

#include <cmath>

namespace earol {

constexpr double kPi = 3.14159265358979323846;
constexpr double kGravity = 9.81;  ///< standard gravity magnitude used by earol [m/s²]

constexpr double deg_to_rad(double deg) { return deg * kPi / 180.0; }
constexpr double rad_to_deg(double rad) { return rad * 180.0 / kPi; }

template <typename T>
constexpr T square(T x) {
  return x * x;
}

}  // namespace earol
