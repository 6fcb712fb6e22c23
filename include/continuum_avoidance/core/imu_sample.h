#pragma once
/// \file imu_sample.h
/// \brief One end-disk IMU reading as the controller consumes it (a plain struct; the ROS layer fills it from
/// sensor_msgs/Imu, the motor driver from the device's state frames).

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace continuum_avoidance {

/// \brief Orientation and angular velocity of one segment's end disk.
struct ImuSample {
  /// Orientation of the end-disk (IMU) frame in the world frame (the robot base's reference). Need not be exactly
  /// unit: the controller renormalises it and rejects a norm outside [1 - tol, 1 + tol] (zero quaternion).
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  ///< in the IMU (end-disk) frame [rad/s]
  double stamp = -1.0;  ///< time the reading was taken [s], on the controller's clock; < 0: never received
};

}  // namespace continuum_avoidance
