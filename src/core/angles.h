#pragma once
// Angles that several stages' options share as their default, written once here.

namespace hexcycle {

// Degrees: an edge whose two face normals differ by more is sharp (a feature line).
inline constexpr double kSharpAngleDeg = 30;

// Degrees: faces whose normals differ by at most this lie in one plane.
inline constexpr double kPlaneAngleDeg = 0.01;

}  // namespace hexcycle
