#include "nav_core/common/drive_command.hpp"

#include <algorithm>
#include <cmath>

namespace idog::nav {
namespace {

std::int16_t ClampSpeed(double mm_s) {
  return static_cast<std::int16_t>(
      std::clamp<long>(std::lround(mm_s), -kMaxVelocityMmS, kMaxVelocityMmS));
}

}  // namespace

DriveCommand DriveCommand::Direct(int right_mm_s, int left_mm_s) {
  DriveCommand c;
  c.kind = Kind::kDirect;
  c.right_mm_s = ClampSpeed(right_mm_s);
  c.left_mm_s = ClampSpeed(left_mm_s);
  return c;
}

bool DriveCommand::IsStop() const {
  return kind == Kind::kDrive ? velocity_mm_s == 0 : (right_mm_s == 0 && left_mm_s == 0);
}

DriveCommand DriveFromCurvature(double speed_mps, double curvature_per_m) {
  const double v_mm = speed_mps * 1000.0;
  DriveCommand c;
  c.velocity_mm_s = ClampSpeed(v_mm);
  if (c.velocity_mm_s == 0) return DriveCommand::Stop();
  if (std::abs(curvature_per_m) < 1e-3) return c;  // Radius beyond 1 km: straight.
  const double r_mm = 1000.0 / curvature_per_m;
  if (std::abs(r_mm) > kMaxRadiusMm) {
    // Wheel speeds for the arc: v (1 -+ b k / 2), scaled down together if one would exceed
    // the limit, so the arc keeps its curvature.
    double right = v_mm * (1.0 + kWheelBaseM * curvature_per_m / 2.0);
    double left = v_mm * (1.0 - kWheelBaseM * curvature_per_m / 2.0);
    const double m = std::max(std::abs(right), std::abs(left));
    if (m > kMaxVelocityMmS) {
      right *= kMaxVelocityMmS / m;
      left *= kMaxVelocityMmS / m;
    }
    return DriveCommand::Direct(static_cast<int>(std::lround(right)),
                                static_cast<int>(std::lround(left)));
  }
  long r = std::lround(r_mm);
  if (std::abs(r) < 2) r = r >= 0 ? 2 : -2;  // Never the spin codes.
  c.radius_mm = static_cast<std::int16_t>(r);
  return c;
}

DriveCommand Spin(double wheel_speed_mps, bool left) {
  DriveCommand c;
  c.velocity_mm_s = static_cast<std::int16_t>(
      std::clamp<long>(std::lround(std::abs(wheel_speed_mps) * 1000.0), 0, kMaxVelocityMmS));
  c.radius_mm = left ? kRadiusSpinLeft : kRadiusSpinRight;
  return c;
}

BodyVelocity ToBodyVelocity(const DriveCommand& command) {
  if (command.kind == DriveCommand::Kind::kDirect) {
    const double r = command.right_mm_s / 1000.0, l = command.left_mm_s / 1000.0;
    return {(r + l) / 2.0, (r - l) / kWheelBaseM};
  }
  const double v = command.velocity_mm_s / 1000.0;
  if (command.IsStraight()) return {v, 0.0};
  if (command.IsSpin()) {
    // Both wheels at |v| in opposite directions.
    const double w = 2.0 * v / kWheelBaseM;
    return {0.0, command.radius_mm == kRadiusSpinLeft ? w : -w};
  }
  const double radius_m = command.radius_mm / 1000.0;
  return {v, v / radius_m};
}

}  // namespace idog::nav
