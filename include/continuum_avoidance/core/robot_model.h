#pragma once
/// \file robot_model.h
/// \brief The immutable description of a multi-segment tendon-driven continuum robot.
///
/// Units: lengths in metres, tendon angles in degrees in the file (radians in memory), bending limits in radians.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace YAML {
class Node;
}

namespace continuum_avoidance {

/// \brief One constant-curvature segment and its tendons.
struct SegmentParams {
  double length = 0.0;              ///< backbone length L [m]
  double disk_radius = 0.0;         ///< disk (body tube) radius [m]
  int disk_count = 0;               ///< spacer disks of this segment; disk j (1..N) sits at arc j*L/N, the last one on the segment end
  double tendon_hole_radius = 0.0;  ///< distance of the tendon holes from the backbone [m]
  std::vector<double> tendon_angles;  ///< angle of each tendon terminating at this segment's end disk [rad], from the segment's local x axis
  double theta_max = 0.0;           ///< bending limit [rad], theta in [0, theta_max]
};

/// \brief A rigid transform: x_parent = R * x_child + p.
struct Frame {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  ///< orientation
  Eigen::Vector3d p = Eigen::Vector3d::Zero();      ///< origin [m]
  /// \brief Maps a point from this frame to the parent frame.
  Eigen::Vector3d operator*(const Eigen::Vector3d& x) const { return R * x + p; }
  /// \brief Composition (this * other).
  Frame operator*(const Frame& o) const { return Frame{R * o.R, R * o.p + p}; }
};

/// \brief The robot: segments from base to tip and the base pose in the world frame.
///
/// Immutable after construction; all queries are const. Kinematic state lives in KinematicsData.
class RobotModel {
 public:
  /// \brief Builds and validates a model; throws ConfigError naming every bad field (source = `source`).
  RobotModel(std::vector<SegmentParams> segments, const Frame& base = Frame(), const std::string& source = "robot model");

  /// \brief Loads a model from a YAML file (format: config/robot.yaml); throws ConfigError naming file, key, problem.
  static RobotModel fromYamlFile(const std::string& path);
  /// \brief Loads a model from YAML text; `source` is the name used in errors.
  static RobotModel fromYamlString(const std::string& text, const std::string& source = "<string>");

  /// \brief Loads a model from an already parsed YAML map (as embedded in other files); `source` names it in errors.
  static RobotModel fromYamlNode(const YAML::Node& root, const std::string& source);

  /// \brief Number of segments n.
  int numSegments() const { return static_cast<int>(segments_.size()); }
  /// \brief Number of configuration variables, 2n: [theta_1, phi_1, ..., theta_n, phi_n].
  int numJoints() const { return 2 * numSegments(); }
  /// \brief Segment k (0-based).
  const SegmentParams& segment(int k) const { return segments_[k]; }
  const std::vector<SegmentParams>& segments() const { return segments_; }
  /// \brief Pose of the robot base (the first segment's base frame) in the world frame.
  const Frame& base() const { return base_; }
  /// \brief Total backbone length [m].
  double totalLength() const { return segment_start_.back(); }
  /// \brief Arc length where segment k starts [m]; segmentStart(n) == totalLength().
  double segmentStart(int k) const { return segment_start_[k]; }
  /// \brief Segment containing arc length s (clamped to [0, totalLength]); a segment end belongs to that segment.
  int segmentAt(double s) const;
  /// \brief Total number of disks over all segments.
  int numDisks() const { return static_cast<int>(disk_arc_.size()); }
  /// \brief Arc length of disk i (0-based over the whole robot) [m].
  double diskArcLength(int i) const { return disk_arc_[i]; }
  /// \brief Segment that disk i belongs to.
  int diskSegment(int i) const { return disk_segment_[i]; }
  /// \brief Total number of tendons over all segments.
  int numTendons() const { return static_cast<int>(tendon_segment_.size()); }
  /// \brief Segment whose end disk tendon i terminates at (tendons are numbered segment by segment).
  int tendonSegment(int i) const { return tendon_segment_[i]; }
  /// \brief Angle of tendon i [rad] from the local x axis.
  double tendonAngle(int i) const { return tendon_angle_[i]; }
  /// \brief Index of the first tendon of segment k.
  int firstTendon(int k) const { return first_tendon_[k]; }

 private:
  std::vector<SegmentParams> segments_;
  Frame base_;
  std::vector<double> segment_start_;
  std::vector<double> disk_arc_;
  std::vector<int> disk_segment_;
  std::vector<int> tendon_segment_;
  std::vector<double> tendon_angle_;
  std::vector<int> first_tendon_;
};

/// \brief Rotation from roll-pitch-yaw [rad]: R = Rz(yaw) Ry(pitch) Rx(roll) (the ROS/URDF convention).
Eigen::Matrix3d rpyToMatrix(double roll, double pitch, double yaw);

}  // namespace continuum_avoidance
