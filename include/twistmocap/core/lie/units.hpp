#pragma once
// Degrees appear only at the edges (clinical outputs, reports, file formats that use them);
// inside, angles are radians (DESIGN §4). One pair of constants, named by direction, so that
// `x * kDegPerRad` reads as "x in degrees".

#include <numbers>

namespace twistmocap {

inline constexpr double kDegPerRad = 180.0 / std::numbers::pi;  ///< rad → deg: θ_deg = θ * kDegPerRad
inline constexpr double kRadPerDeg = std::numbers::pi / 180.0;  ///< deg → rad: θ = θ_deg * kRadPerDeg

constexpr double to_degrees(double rad) { return rad * kDegPerRad; }
constexpr double to_radians(double deg) { return deg * kRadPerDeg; }

}  // namespace twistmocap
