#pragma once

#include <array>

namespace atom_rviz_calibration
{
/**
 * @brief Roll/pitch/yaw in the URDF convention (fixed axes X, Y, Z; q = Rz(yaw) Ry(pitch) Rx(roll)).
 *
 * Angles are in radians, quaternions in ROS order [x, y, z, w].
 */
struct Rpy
{
  double roll = 0.0;
  double pitch = 0.0;
  double yaw = 0.0;
};

/** @brief Unit quaternion [x, y, z, w] of R = Rz(yaw) Ry(pitch) Rx(roll) (angles in radians). */
std::array<double, 4> quaternionFromRpy(const Rpy& rpy);

/**
 * @brief Roll/pitch/yaw (radians) of a quaternion [x, y, z, w]; the inverse of quaternionFromRpy.
 *
 * The quaternion need not be normalised. Pitch is in [-pi/2, pi/2], roll and yaw in (-pi, pi].
 * At pitch = +-pi/2 (gimbal lock) the roll is set to 0 and the whole rotation about z goes to yaw.
 */
Rpy rpyFromQuaternion(const std::array<double, 4>& xyzw);

}  // namespace atom_rviz_calibration
