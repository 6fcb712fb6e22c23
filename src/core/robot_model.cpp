#include "continuum_avoidance/core/robot_model.h"

#include <algorithm>
#include <cmath>

#include "continuum_avoidance/core/errors.h"
#include "continuum_avoidance/core/yaml_util.h"

namespace continuum_avoidance {

Eigen::Matrix3d rpyToMatrix(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

namespace {
void validateSegments(const std::vector<SegmentParams>& segs, const Frame& base, ProblemList& pr) {
  if (segs.empty()) pr.add("segments", "must list at least one segment");
  for (size_t k = 0; k < segs.size(); ++k) {
    const SegmentParams& s = segs[k];
    const std::string key = "segments[" + std::to_string(k) + "]";
    auto positive = [&](double v, const char* name, const char* unit) {
      if (!std::isfinite(v) || v <= 0.0)
        pr.add(key + "." + name, std::string("must be > 0 ") + unit + " (got " + std::to_string(v) + ")");
    };
    positive(s.length, "length", "m");
    positive(s.disk_radius, "disk_radius", "m");
    positive(s.tendon_hole_radius, "tendon_hole_radius", "m");
    if (s.disk_count < 1) pr.add(key + ".disk_count", "must be >= 1 (got " + std::to_string(s.disk_count) + ")");
    if (!std::isfinite(s.theta_max) || s.theta_max <= 0.0 || s.theta_max > M_PI)
      pr.add(key + ".theta_max", "must be in (0, pi] rad (got " + std::to_string(s.theta_max) + ")");
    if (std::isfinite(s.tendon_hole_radius) && std::isfinite(s.disk_radius) && s.tendon_hole_radius > s.disk_radius)
      pr.add(key + ".tendon_hole_radius", "must not exceed disk_radius (" + std::to_string(s.tendon_hole_radius) +
                                              " > " + std::to_string(s.disk_radius) + " m)");
    if (s.tendon_angles.empty()) pr.add(key + ".tendon_angles_deg", "must list at least one tendon");
    for (size_t i = 0; i < s.tendon_angles.size(); ++i)
      if (!std::isfinite(s.tendon_angles[i]))
        pr.add(key + ".tendon_angles_deg[" + std::to_string(i) + "]", "must be finite");
    // Two tendons (2 independent directions) are the minimum to invert the segment's own tendon map.
    if (s.tendon_angles.size() >= 1) {
      bool spans = false;
      for (size_t i = 0; i < s.tendon_angles.size() && !spans; ++i)
        for (size_t j = i + 1; j < s.tendon_angles.size() && !spans; ++j)
          spans = std::abs(std::sin(s.tendon_angles[j] - s.tendon_angles[i])) > 1e-6;
      if (!spans) pr.add(key + ".tendon_angles_deg", "needs two tendons at non-parallel angles to bend in every plane");
    }
  }
  if (!base.p.allFinite() || !base.R.allFinite()) pr.add("base", "pose must be finite");
  else if (!(base.R.transpose() * base.R).isApprox(Eigen::Matrix3d::Identity(), 1e-6) || base.R.determinant() < 0)
    pr.add("base", "orientation must be a rotation");
}
}  // namespace

RobotModel::RobotModel(std::vector<SegmentParams> segments, const Frame& base, const std::string& source)
    : segments_(std::move(segments)), base_(base) {
  ProblemList pr;
  validateSegments(segments_, base_, pr);
  pr.throwIfAny(source);
  segment_start_.assign(1, 0.0);
  for (size_t k = 0; k < segments_.size(); ++k) {
    const SegmentParams& s = segments_[k];
    segment_start_.push_back(segment_start_.back() + s.length);
    for (int j = 1; j <= s.disk_count; ++j) {
      disk_arc_.push_back(segment_start_[k] + s.length * j / s.disk_count);
      disk_segment_.push_back(static_cast<int>(k));
    }
    first_tendon_.push_back(static_cast<int>(tendon_segment_.size()));
    for (double a : s.tendon_angles) {
      tendon_segment_.push_back(static_cast<int>(k));
      tendon_angle_.push_back(a);
    }
  }
  first_tendon_.push_back(static_cast<int>(tendon_segment_.size()));
}

int RobotModel::segmentAt(double s) const {
  const int n = numSegments();
  for (int k = 0; k < n - 1; ++k)
    if (s <= segment_start_[k + 1]) return k;
  return n - 1;
}

RobotModel RobotModel::fromYamlFile(const std::string& path) { return fromYamlNode(yaml_util::loadFile(path), path); }

RobotModel RobotModel::fromYamlString(const std::string& text, const std::string& source) {
  return fromYamlNode(yaml_util::loadString(text, source), source);
}

RobotModel RobotModel::fromYamlNode(const YAML::Node& root, const std::string& source) {
  ProblemList pr;
  yaml_util::checkKnownKeys(root, {"name", "base", "segments"}, "", pr);
  Frame base;
  if (root["base"].IsDefined() && !root["base"].IsNull()) {
    const YAML::Node b = root["base"];
    yaml_util::checkKnownKeys(b, {"position", "rpy", "quaternion"}, "base", pr);
    if (auto p = yaml_util::getVector3(b, "position", "base", pr, false)) base.p = *p;
    if (auto R = yaml_util::getOrientation(b, "base", pr)) base.R = *R;
  }
  std::vector<SegmentParams> segs;
  const YAML::Node s = root["segments"];
  if (!s.IsDefined() || s.IsNull()) {
    pr.add("segments", "missing");
  } else if (!s.IsSequence()) {
    pr.add("segments", "must be a list of segments");
  } else {
    for (size_t k = 0; k < s.size(); ++k) {
      const std::string key = "segments[" + std::to_string(k) + "]";
      const YAML::Node n = s[k];
      if (!n.IsMap()) {
        pr.add(key, "must be a map");
        continue;
      }
      yaml_util::checkKnownKeys(n, {"length", "disk_radius", "disk_count", "tendon_hole_radius", "tendon_angles_deg",
                                    "theta_max"},
                                key, pr);
      SegmentParams sp;
      // Missing values stay NaN / invalid so that validation below does not report them twice.
      sp.length = yaml_util::getDouble(n, "length", key, pr).value_or(1.0);
      sp.disk_radius = yaml_util::getDouble(n, "disk_radius", key, pr).value_or(1.0);
      sp.disk_count = static_cast<int>(yaml_util::getInt(n, "disk_count", key, pr).value_or(1));
      sp.tendon_hole_radius = yaml_util::getDouble(n, "tendon_hole_radius", key, pr).value_or(1.0);
      sp.theta_max = yaml_util::getDouble(n, "theta_max", key, pr).value_or(1.0);
      if (auto a = yaml_util::getDoubleList(n, "tendon_angles_deg", key, pr)) {
        for (double d : *a) sp.tendon_angles.push_back(d * M_PI / 180.0);
      } else {
        sp.tendon_angles = {0.0, M_PI / 2};  // placeholder: the problem is already recorded
      }
      segs.push_back(sp);
    }
  }
  // Range checks happen in the constructor; collect both kinds of problem into one error.
  if (!pr.empty() && !segs.empty()) {
    try {
      RobotModel check(segs, base, source);
    } catch (const ConfigError& e) {
      std::vector<std::string> all = pr.items();
      for (const auto& p : e.problems())
        if (std::find(all.begin(), all.end(), p) == all.end()) all.push_back(p);
      throw ConfigError(source, all);
    }
  }
  pr.throwIfAny(source);
  return RobotModel(std::move(segs), base, source);
}

}  // namespace continuum_avoidance
