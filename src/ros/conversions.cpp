#include "continuum_avoidance/ros/conversions.h"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

namespace continuum_avoidance {

namespace {
std::string fmt(double v) {
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}
}  // namespace

bool configurationFromMsg(const RobotModel& model, const Configuration& msg, Eigen::VectorXd& q, std::string& why) {
  const int n = model.numSegments();
  if (static_cast<int>(msg.theta.size()) != n || static_cast<int>(msg.phi.size()) != n) {
    why = "configuration: theta and phi need " + std::to_string(n) + " values each (got " +
          std::to_string(msg.theta.size()) + " and " + std::to_string(msg.phi.size()) + ")";
    return false;
  }
  q.resize(2 * n);
  for (int k = 0; k < n; ++k) {
    double th = msg.theta[k];
    const double ph = msg.phi[k];
    if (!std::isfinite(th) || !std::isfinite(ph)) {
      why = "configuration: segment " + std::to_string(k + 1) + " has a non-finite value (theta " + fmt(th) +
            ", phi " + fmt(ph) + ")";
      return false;
    }
    const double tmax = model.segment(k).theta_max;
    if (th < -kThetaTolerance || th > tmax + kThetaTolerance) {
      why = "configuration: theta_" + std::to_string(k + 1) + " = " + fmt(th) + " rad is outside [0, theta_max = " +
            fmt(tmax) + "]";
      return false;
    }
    if (std::abs(ph) > 4.0 * M_PI) {
      why = "configuration: phi_" + std::to_string(k + 1) + " = " + fmt(ph) + " rad is not an angle in [-pi, pi]";
      return false;
    }
    th = std::min(std::max(th, 0.0), tmax);
    q[2 * k] = th;
    q[2 * k + 1] = ph;
  }
  return true;
}

void configurationToMsg(const Eigen::VectorXd& q, Configuration& msg) {
  const int n = static_cast<int>(q.size() / 2);
  msg.theta.resize(n);
  msg.phi.resize(n);
  for (int k = 0; k < n; ++k) {
    msg.theta[k] = q[2 * k];
    msg.phi[k] = q[2 * k + 1];
  }
}

geometry_msgs::Point toPoint(const Eigen::Vector3d& p) {
  geometry_msgs::Point m;
  m.x = p.x();
  m.y = p.y();
  m.z = p.z();
  return m;
}

geometry_msgs::Vector3 toVector3(const Eigen::Vector3d& v) {
  geometry_msgs::Vector3 m;
  m.x = v.x();
  m.y = v.y();
  m.z = v.z();
  return m;
}

Eigen::Vector3d fromPoint(const geometry_msgs::Point& p) { return Eigen::Vector3d(p.x, p.y, p.z); }
Eigen::Vector3d fromVector3(const geometry_msgs::Vector3& v) { return Eigen::Vector3d(v.x, v.y, v.z); }

geometry_msgs::Pose toPose(const Frame& f) {
  geometry_msgs::Pose m;
  m.position = toPoint(f.p);
  Eigen::Quaterniond q(f.R);
  q.normalize();
  m.orientation.x = q.x();
  m.orientation.y = q.y();
  m.orientation.z = q.z();
  m.orientation.w = q.w();
  return m;
}

geometry_msgs::Transform toTransform(const Frame& f) {
  const geometry_msgs::Pose p = toPose(f);
  geometry_msgs::Transform t;
  t.translation.x = p.position.x;
  t.translation.y = p.position.y;
  t.translation.z = p.position.z;
  t.rotation = p.orientation;
  return t;
}

bool isFinite(const geometry_msgs::Point& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

bool fromPose(const geometry_msgs::Pose& pose, Frame& f, std::string& why) {
  if (!isFinite(pose.position)) {
    why = "position: must be finite";
    return false;
  }
  const auto& o = pose.orientation;
  if (!std::isfinite(o.x) || !std::isfinite(o.y) || !std::isfinite(o.z) || !std::isfinite(o.w)) {
    why = "orientation: must be finite";
    return false;
  }
  const double norm = std::sqrt(o.x * o.x + o.y * o.y + o.z * o.z + o.w * o.w);
  if (std::abs(norm - 1.0) > 1e-3) {
    why = "orientation: quaternion norm must be 1 within 1e-3 (got " + fmt(norm) + ")";
    return false;
  }
  const Eigen::Quaterniond q(o.w / norm, o.x / norm, o.y / norm, o.z / norm);
  f.R = q.toRotationMatrix();
  f.p = fromPoint(pose.position);
  return true;
}

double partBoundingRadius(const ConvexPart& part) {
  switch (part.type) {
    case ShapeType::Sphere:
      return part.radius;
    case ShapeType::Box:
      return 0.5 * part.size.norm();
    case ShapeType::Cylinder:
      return std::hypot(part.radius, 0.5 * part.height);
    case ShapeType::Capsule:
      return 0.5 * part.height + part.radius;
    case ShapeType::Convex: {
      double r = 0.0;
      for (const auto& v : part.vertices) r = std::max(r, v.norm());
      return r;
    }
  }
  return 0.0;
}

namespace {

/// Reads type/dimensions/vertices of one part; appends "prefix.field: problem" to problems.
bool partFromFields(uint8_t type, const std::vector<double>& dims, const std::vector<geometry_msgs::Point>& vertices,
                    const std::string& prefix, ConvexPart& part, std::vector<std::string>& problems) {
  auto need = [&](size_t n, const char* layout) {
    if (dims.size() != n) {
      problems.push_back(prefix + ".dimensions: needs " + std::to_string(n) + " values " + layout + " (got " +
                         std::to_string(dims.size()) + ")");
      return false;
    }
    return true;
  };
  switch (type) {
    case ObstaclePart::SPHERE:
      part.type = ShapeType::Sphere;
      if (!need(1, "[radius]")) return false;
      part.radius = dims[0];
      break;
    case ObstaclePart::BOX:
      part.type = ShapeType::Box;
      if (!need(3, "[size_x, size_y, size_z]")) return false;
      part.size = Eigen::Vector3d(dims[0], dims[1], dims[2]);
      break;
    case ObstaclePart::CYLINDER:
      part.type = ShapeType::Cylinder;
      if (!need(2, "[height, radius]")) return false;
      part.height = dims[0];
      part.radius = dims[1];
      break;
    case ObstaclePart::CAPSULE:
      part.type = ShapeType::Capsule;
      if (!need(2, "[height, radius]")) return false;
      part.height = dims[0];
      part.radius = dims[1];
      break;
    case ObstaclePart::CONVEX:
      part.type = ShapeType::Convex;
      if (!dims.empty()) {
        problems.push_back(prefix + ".dimensions: must be empty for a convex polytope (got " +
                           std::to_string(dims.size()) + " values)");
        return false;
      }
      break;
    default:
      problems.push_back(prefix + ".type: unknown shape type " + std::to_string(type));
      return false;
  }
  if (type != ObstaclePart::CONVEX && !vertices.empty()) {
    problems.push_back(prefix + ".vertices: only for convex polytopes");
    return false;
  }
  part.vertices.clear();
  for (size_t i = 0; i < vertices.size(); ++i) {
    if (!isFinite(vertices[i])) {
      problems.push_back(prefix + ".vertices[" + std::to_string(i) + "]: must be finite");
      return false;
    }
    part.vertices.push_back(fromPoint(vertices[i]));
  }
  // The bounding radius is only meaningful for finite positive sizes; validateObstacle() judges those.
  const double br = partBoundingRadius(part);
  part.bounding_radius = std::isfinite(br) ? br : 0.0;
  return true;
}

}  // namespace

bool obstacleFromMsg(const SceneObstacle& msg, Obstacle& out, std::vector<std::string>& problems) {
  const size_t before = problems.size();
  const std::string name = msg.name.empty() ? std::string("<unnamed>") : msg.name;
  out = Obstacle();
  out.name = msg.name;
  if (msg.name.empty()) problems.push_back(name + ".name: must not be empty");
  std::string why;
  if (!fromPose(msg.pose, out.pose, why)) problems.push_back(name + ".pose." + why);
  const Eigen::Vector3d v = fromVector3(msg.twist.linear);
  if (!v.allFinite()) {
    problems.push_back(name + ".twist.linear: must be finite");
  } else if (v.squaredNorm() > 0.0) {
    out.motion.type = MotionModel::Type::Linear;
    out.motion.velocity = v;
  }
  if (msg.type == SceneObstacle::COMPOSITE) {
    out.composite = true;
    if (msg.parts.empty()) problems.push_back(name + ".parts: a composite obstacle needs at least one part");
    if (!msg.dimensions.empty() || !msg.vertices.empty())
      problems.push_back(name + ".dimensions: unused for a composite obstacle (give the parts' instead)");
    for (size_t i = 0; i < msg.parts.size(); ++i) {
      const std::string prefix = name + ".parts[" + std::to_string(i) + "]";
      ConvexPart part;
      if (!partFromFields(msg.parts[i].type, msg.parts[i].dimensions, msg.parts[i].vertices, prefix, part, problems))
        continue;
      if (!fromPose(msg.parts[i].pose, part.pose, why)) {
        problems.push_back(prefix + ".pose." + why);
        continue;
      }
      out.parts.push_back(part);
    }
  } else {
    if (!msg.parts.empty()) problems.push_back(name + ".parts: only for composite obstacles");
    ConvexPart part;
    if (partFromFields(msg.type, msg.dimensions, msg.vertices, name, part, problems)) out.parts.push_back(part);
  }
  if (problems.size() == before) {
    for (const auto& p : validateObstacle(out)) problems.push_back(name + "." + p);
  }
  return problems.size() == before;
}

bool obstaclesFromMsg(const ObstacleArray& msg, std::vector<Obstacle>& out, std::vector<std::string>& problems) {
  const size_t before = problems.size();
  out.clear();
  out.reserve(msg.obstacles.size());
  std::set<std::string> names;
  for (const auto& m : msg.obstacles) {
    Obstacle o;
    if (!obstacleFromMsg(m, o, problems)) continue;
    if (!names.insert(o.name).second) {
      problems.push_back(o.name + ".name: duplicate obstacle name");
      continue;
    }
    out.push_back(std::move(o));
  }
  if (problems.size() != before) {
    out.clear();
    return false;
  }
  return true;
}

namespace {
void partToFields(const ConvexPart& p, uint8_t& type, std::vector<double>& dims,
                  std::vector<geometry_msgs::Point>& vertices) {
  dims.clear();
  vertices.clear();
  switch (p.type) {
    case ShapeType::Sphere:
      type = ObstaclePart::SPHERE;
      dims = {p.radius};
      break;
    case ShapeType::Box:
      type = ObstaclePart::BOX;
      dims = {p.size.x(), p.size.y(), p.size.z()};
      break;
    case ShapeType::Cylinder:
      type = ObstaclePart::CYLINDER;
      dims = {p.height, p.radius};
      break;
    case ShapeType::Capsule:
      type = ObstaclePart::CAPSULE;
      dims = {p.height, p.radius};
      break;
    case ShapeType::Convex:
      type = ObstaclePart::CONVEX;
      for (const auto& v : p.vertices) vertices.push_back(toPoint(v));
      break;
  }
}

/// True if a part's own pose is the identity (a simple obstacle stores its shape in the obstacle frame).
bool isIdentity(const Frame& f) { return f.p.norm() == 0.0 && (f.R - Eigen::Matrix3d::Identity()).norm() == 0.0; }
}  // namespace

void obstacleToMsg(const Obstacle& o, double t, SceneObstacle& msg) {
  msg.name = o.name;
  msg.pose = toPose(o.poseAt(t));
  msg.twist = geometry_msgs::Twist();
  msg.twist.linear = toVector3(o.velocityAt(t));
  msg.parts.clear();
  if (o.composite || o.parts.size() != 1 || !isIdentity(o.parts[0].pose)) {
    msg.type = SceneObstacle::COMPOSITE;
    msg.dimensions.clear();
    msg.vertices.clear();
    for (const auto& p : o.parts) {
      ObstaclePart pm;
      partToFields(p, pm.type, pm.dimensions, pm.vertices);
      pm.pose = toPose(p.pose);
      msg.parts.push_back(pm);
    }
  } else {
    partToFields(o.parts[0], msg.type, msg.dimensions, msg.vertices);
  }
}

void clearancesToMsg(const DistanceResult& r, const std::vector<Obstacle>& obstacles, ClearanceArray& msg) {
  msg.clearances.resize(r.pairs.size());
  for (size_t i = 0; i < r.pairs.size(); ++i) {
    const PairDistance& p = r.pairs[i];
    Clearance& c = msg.clearances[i];
    c.segment = p.segment;
    c.piece = p.piece;
    c.obstacle = (p.obstacle >= 0 && p.obstacle < static_cast<int>(obstacles.size())) ? obstacles[p.obstacle].name
                                                                                        : std::string();
    c.part = p.part;
    c.distance = p.distance;
    c.culled = p.culled;
    c.trusted = p.trusted;
    c.point_on_body = toPoint(p.culled ? Eigen::Vector3d::Zero() : p.point_on_body);
    c.point_on_obstacle = toPoint(p.culled ? Eigen::Vector3d::Zero() : p.point_on_obstacle);
    c.normal = toVector3(p.normal);
  }
  msg.min_index = r.min_pair;
  msg.min_distance = r.min_pair >= 0 ? r.min_distance : std::numeric_limits<double>::infinity();
}

void stepResultToMsg(const StepResult& r, TrackingStatus& msg) {
  msg.status = static_cast<uint8_t>(r.status);
  msg.status_name = trackStatusName(r.status);
  msg.text = r.message;
  msg.tip = toPoint(r.tip);
  msg.error = r.error;
  msg.min_clearance = r.min_clearance;
  msg.closest_obstacle = r.closest_obstacle;
  msg.solve_time_us = r.solve_time_us;
  msg.evaluations = r.evaluations;
  msg.nlopt_result = r.nlopt_result;
}

std::string joinProblems(const std::vector<std::string>& problems, size_t max_items) {
  std::string s;
  for (size_t i = 0; i < problems.size() && i < max_items; ++i) s += (i ? "; " : "") + problems[i];
  if (problems.size() > max_items) s += "; ... (" + std::to_string(problems.size() - max_items) + " more)";
  return s;
}

// The message constants must be the core's enum values (a static check, so they can never drift apart).
static_assert(TrackingStatus::TRACKING == static_cast<int>(TrackStatus::TRACKING), "status codes");
static_assert(TrackingStatus::BLOCKED == static_cast<int>(TrackStatus::BLOCKED), "status codes");
static_assert(TrackingStatus::UNREACHABLE == static_cast<int>(TrackStatus::UNREACHABLE), "status codes");
static_assert(TrackingStatus::LIMITED == static_cast<int>(TrackStatus::LIMITED), "status codes");
static_assert(TrackingStatus::RECOVERING == static_cast<int>(TrackStatus::RECOVERING), "status codes");
static_assert(TrackingStatus::HOLD == static_cast<int>(TrackStatus::HOLD), "status codes");
static_assert(TrackingStatus::INVALID_INPUT == static_cast<int>(TrackStatus::INVALID_INPUT), "status codes");

}  // namespace continuum_avoidance
