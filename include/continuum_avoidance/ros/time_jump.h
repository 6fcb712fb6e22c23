#pragma once
/// \file time_jump.h
/// \brief Detects backward jumps of ROS time (a looping bag, a restarted simulation), so that nodes reset their
/// buffers instead of wedging (tf2 does the same for its buffer).

#include <ros/time.h>

namespace continuum_avoidance {

class TimeJumpDetector {
 public:
  /// \brief `tolerance` [s]: a step back smaller than this is not a jump (clock jitter).
  explicit TimeJumpDetector(double tolerance = 1e-3) : tolerance_(tolerance) {}
  /// \brief Feeds the current time; true if it went back by more than the tolerance since the last call.
  bool jumpedBack(const ros::Time& now) {
    const bool jumped = !last_.isZero() && (last_ - now).toSec() > tolerance_;
    last_ = now;
    return jumped;
  }
  void reset() { last_ = ros::Time(); }

 private:
  double tolerance_;
  ros::Time last_;
};

}  // namespace continuum_avoidance
