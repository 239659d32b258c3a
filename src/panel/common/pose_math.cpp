#include "atom_rviz_calibration/common/pose_math.h"

#include <algorithm>
#include <cmath>

namespace atom_rviz_calibration
{
std::array<double, 4> quaternionFromRpy(const Rpy& rpy)
{
  const double cr = std::cos(rpy.roll / 2), sr = std::sin(rpy.roll / 2);
  const double cp = std::cos(rpy.pitch / 2), sp = std::sin(rpy.pitch / 2);
  const double cy = std::cos(rpy.yaw / 2), sy = std::sin(rpy.yaw / 2);
  // q = qz(yaw) * qy(pitch) * qx(roll)
  return { sr * cp * cy - cr * sp * sy,    // x
           cr * sp * cy + sr * cp * sy,    // y
           cr * cp * sy - sr * sp * cy,    // z
           cr * cp * cy + sr * sp * sy };  // w
}

Rpy rpyFromQuaternion(const std::array<double, 4>& xyzw)
{
  double x = xyzw[0], y = xyzw[1], z = xyzw[2], w = xyzw[3];
  const double n = std::sqrt(x * x + y * y + z * z + w * w);
  if (n > 0)
  {
    x /= n;
    y /= n;
    z /= n;
    w /= n;
  }
  // Rotation matrix entries needed for R = Rz Ry Rx.
  const double r00 = 1 - 2 * (y * y + z * z);
  const double r10 = 2 * (x * y + w * z);
  const double r20 = 2 * (x * z - w * y);
  const double r21 = 2 * (y * z + w * x);
  const double r22 = 1 - 2 * (x * x + y * y);
  const double r01 = 2 * (x * y - w * z);
  const double r11 = 1 - 2 * (x * x + z * z);

  Rpy out;
  const double s = std::clamp(-r20, -1.0, 1.0);
  out.pitch = std::asin(s);
  if (std::abs(s) > 1.0 - 1e-12)
  {
    // Gimbal lock: only roll -/+ yaw is defined; put it all into yaw.
    out.roll = 0.0;
    out.yaw = std::atan2(-r01, r11);
  }
  else
  {
    out.roll = std::atan2(r21, r22);
    out.yaw = std::atan2(r10, r00);
  }
  return out;
}

}  // namespace atom_rviz_calibration
