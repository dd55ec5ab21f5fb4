#pragma once
/// @file joint_units.hpp
/// The units a controller writes joints in: pa10cal's SI (rad, m for a prismatic joint), or the
/// vendors' degrees (mm for a prismatic joint: ABB's jointtarget, KUKA's E6AXIS, most logs).
#include <numbers>

namespace pa10::io {

enum class JointUnits { kRad, kDeg };  ///< kDeg: revolute joints in degrees, prismatic in mm

/// A joint value as written, in SI (rad, m).
inline double joint_si(double written, JointUnits u, bool prismatic) {
  if (u == JointUnits::kRad) return written;
  return prismatic ? written * 1e-3 : written * std::numbers::pi / 180.0;
}
/// An SI joint value as `u` writes it.
inline double joint_written(double si, JointUnits u, bool prismatic) {
  if (u == JointUnits::kRad) return si;
  return prismatic ? si * 1e3 : si * 180.0 / std::numbers::pi;
}

}  // namespace pa10::io
