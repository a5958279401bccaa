// What the controller asks of the base, in the iRobot Create's own terms
// (../shared/specs/create_oi.md). Either an OI Drive: velocity in mm/s (-500..500) and turning
// radius in mm (-2000..2000, + = arc left), with the special radii for straight ahead and for
// spinning in place; or an OI Drive Direct: each wheel's speed in mm/s. Drive's gentlest arc is
// a 2 m radius, far too sharp for the small corrections that keep a robot parallel to a
// corridor (at 0.4 m/s it turns 11 degrees a second), so arcs wider than 2 m are sent as wheel
// speeds.
#pragma once

#include <cstdint>

namespace idog::nav {

constexpr std::int16_t kRadiusStraight = -32768;  // 0x8000.
constexpr std::int16_t kRadiusSpinLeft = 1;       // Counter-clockwise in place.
constexpr std::int16_t kRadiusSpinRight = -1;     // Clockwise in place.
constexpr int kMaxRadiusMm = 2000;
constexpr int kMaxVelocityMmS = 500;
constexpr double kWheelBaseM = 0.258;  // Create: distance between the wheels.

struct DriveCommand {
  enum class Kind { kDrive, kDirect };
  Kind kind = Kind::kDrive;
  std::int16_t velocity_mm_s = 0;            // kDrive.
  std::int16_t radius_mm = kRadiusStraight;  // kDrive.
  std::int16_t right_mm_s = 0;               // kDirect.
  std::int16_t left_mm_s = 0;                // kDirect.

  static DriveCommand Stop() { return {}; }
  static DriveCommand Direct(int right_mm_s, int left_mm_s);
  bool IsStop() const;
  bool IsSpin() const {
    return kind == Kind::kDrive && (radius_mm == kRadiusSpinLeft || radius_mm == kRadiusSpinRight);
  }
  bool IsStraight() const {
    return kind == Kind::kDrive && (radius_mm == kRadiusStraight || radius_mm == 32767);
  }
  bool operator==(const DriveCommand&) const = default;
};

// From a forward speed (m/s, >= 0 or < 0 backwards) and a curvature (1/m, + = left): straight
// when the curvature is negligible, an OI Drive arc for radii of 2 m or less (never the spin
// codes), wheel speeds for wider arcs. Speeds are clamped to the Create's +-500 mm/s.
DriveCommand DriveFromCurvature(double speed_mps, double curvature_per_m);

// Spin in place at `wheel_speed_mps`, left (counter-clockwise) when `left`.
DriveCommand Spin(double wheel_speed_mps, bool left);

// The body motion a command asks for: forward speed (m/s) and yaw rate (rad/s, + = left).
// Drive's velocity is the robot centre's speed along the arc.
struct BodyVelocity {
  double forward_mps = 0;
  double yaw_rate_rps = 0;
};
BodyVelocity ToBodyVelocity(const DriveCommand& command);

}  // namespace idog::nav
