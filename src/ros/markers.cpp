#include "continuum_avoidance/ros/markers.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "continuum_avoidance/ros/conversions.h"

namespace continuum_avoidance {

using visualization_msgs::Marker;

std_msgs::ColorRGBA MarkerColors::rgba(float r, float g, float b, float a) {
  std_msgs::ColorRGBA c;
  c.r = r;
  c.g = g;
  c.b = b;
  c.a = a;
  return c;
}

std_msgs::ColorRGBA clearanceColor(double d, double margin) {
  const double m = std::max(margin, 1e-6);
  // s = 0 at the margin (red), 0.5 at 2.5 margins (yellow), 1 at 4 margins (green).
  const double s = std::min(1.0, std::max(0.0, (d - m) / (3.0 * m)));
  if (s < 0.5) return MarkerColors::rgba(1.0f, static_cast<float>(2.0 * s), 0.0f, 1.0f);
  return MarkerColors::rgba(static_cast<float>(2.0 * (1.0 - s)), 1.0f, 0.0f, 1.0f);
}

namespace {

Marker makeMarker(const std::string& ns, int id, int type, const std::string& frame_id, const ros::Time& stamp) {
  Marker m;
  m.header.frame_id = frame_id;
  m.header.stamp = stamp;
  m.ns = ns;
  m.id = id;
  m.type = type;
  m.action = Marker::ADD;
  m.pose.orientation.w = 1.0;
  m.scale.x = m.scale.y = m.scale.z = 1.0;
  m.frame_locked = false;
  return m;
}

}  // namespace

Marker deleteAllMarker(const std::string& frame_id) {
  Marker m;
  m.header.frame_id = frame_id;
  m.action = Marker::DELETEALL;
  return m;
}

Marker lineStrip(const std::vector<Eigen::Vector3d>& points, const std::string& ns, const std_msgs::ColorRGBA& color,
                 double width, const std::string& frame_id, const ros::Time& stamp) {
  Marker m = makeMarker(ns, 0, Marker::LINE_STRIP, frame_id, stamp);
  m.scale.x = width;
  m.color = color;
  m.points.reserve(points.size());
  for (const auto& p : points) m.points.push_back(toPoint(p));
  return m;
}

Marker textMarker(const std::string& text, const Eigen::Vector3d& position, double height,
                  const std_msgs::ColorRGBA& color, const std::string& frame_id, const ros::Time& stamp) {
  Marker m = makeMarker("status", 0, Marker::TEXT_VIEW_FACING, frame_id, stamp);
  m.pose.position = toPoint(position);
  m.scale.z = height;
  m.color = color;
  m.text = text;
  return m;
}

void addBodyMarkers(const RobotModel& model, const KinematicsData& data, const std::string& frame_id,
                    const ros::Time& stamp, int backbone_samples, visualization_msgs::MarkerArray& out) {
  std::vector<Frame> disks(model.numDisks());
  diskFrames(model, data, disks);
  for (int i = 0; i < model.numDisks(); ++i) {
    Marker m = makeMarker("disks", i, Marker::CYLINDER, frame_id, stamp);
    m.pose = toPose(disks[i]);
    const double r = model.segment(model.diskSegment(i)).disk_radius;
    m.scale.x = m.scale.y = 2.0 * r;
    m.scale.z = 0.004;  // 4 mm thick disks (visual only)
    m.color = MarkerColors::disk();
    out.markers.push_back(m);
  }
  // Base plate, so that the base is visible at every configuration.
  {
    Marker m = makeMarker("disks", model.numDisks(), Marker::CYLINDER, frame_id, stamp);
    m.pose = toPose(data.base);
    const double r = model.segment(0).disk_radius;
    m.scale.x = m.scale.y = 2.5 * r;
    m.scale.z = 0.006;
    m.color = MarkerColors::rgba(0.4f, 0.4f, 0.45f, 1.0f);
    out.markers.push_back(m);
  }
  const int ns = std::max(2, backbone_samples);
  std::vector<Eigen::Vector3d> bb(ns);
  for (int i = 0; i < ns; ++i) bb[i] = frameAt(model, data, model.totalLength() * i / (ns - 1)).p;
  out.markers.push_back(lineStrip(bb, "backbone", MarkerColors::backbone(), 0.004, frame_id, stamp));
  // Tendon i passes through every disk up to its segment's end disk, at its angle in the disk's local frame.
  for (int t = 0; t < model.numTendons(); ++t) {
    const int seg = model.tendonSegment(t);
    const double r = model.segment(seg).tendon_hole_radius;
    const Eigen::Vector3d local(r * std::cos(model.tendonAngle(t)), r * std::sin(model.tendonAngle(t)), 0.0);
    Marker m = makeMarker("tendons", t, Marker::LINE_STRIP, frame_id, stamp);
    m.scale.x = 0.0015;
    m.color = MarkerColors::tendon();
    m.points.push_back(toPoint(data.base * local));
    for (int i = 0; i < model.numDisks() && model.diskSegment(i) <= seg; ++i)
      m.points.push_back(toPoint(disks[i] * local));
    out.markers.push_back(m);
  }
}

std::vector<int> convexHullTriangles(const std::vector<Eigen::Vector3d>& pts) {
  std::vector<int> tris;
  const int n = static_cast<int>(pts.size());
  if (n < 4) return tris;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : pts) centroid += p;
  centroid /= n;
  double scale = 0.0;
  for (const auto& p : pts) scale = std::max(scale, (p - centroid).norm());
  const double eps = 1e-9 * std::max(scale, 1e-9);
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b)
      for (int c = b + 1; c < n; ++c) {
        Eigen::Vector3d nrm = (pts[b] - pts[a]).cross(pts[c] - pts[a]);
        const double len = nrm.norm();
        if (len < 1e-12 * scale * scale) continue;
        nrm /= len;
        bool pos = false, neg = false;
        for (int k = 0; k < n && !(pos && neg); ++k) {
          const double s = nrm.dot(pts[k] - pts[a]);
          if (s > eps) pos = true;
          if (s < -eps) neg = true;
        }
        if (pos && neg) continue;
        // A face (or part of a coplanar face: overlapping triangles are harmless for drawing). Orient outward.
        if (nrm.dot(centroid - pts[a]) > 0.0)
          tris.insert(tris.end(), {a, c, b});
        else
          tris.insert(tris.end(), {a, b, c});
      }
  return tris;
}

void addObstacleMarkers(const std::vector<Obstacle>& obstacles, double t, const std::string& frame_id,
                        const ros::Time& stamp, visualization_msgs::MarkerArray& out) {
  int id = 0;
  for (const auto& o : obstacles) {
    const Frame pose = o.poseAt(t);
    for (const auto& part : o.parts) {
      const Frame f = pose * part.pose;
      Marker m = makeMarker("obstacles", id++, Marker::SPHERE, frame_id, stamp);
      m.color = MarkerColors::obstacle();
      m.pose = toPose(f);
      switch (part.type) {
        case ShapeType::Sphere:
          m.type = Marker::SPHERE;
          m.scale.x = m.scale.y = m.scale.z = 2.0 * part.radius;
          break;
        case ShapeType::Box:
          m.type = Marker::CUBE;
          m.scale.x = part.size.x();
          m.scale.y = part.size.y();
          m.scale.z = part.size.z();
          break;
        case ShapeType::Cylinder:
          m.type = Marker::CYLINDER;
          m.scale.x = m.scale.y = 2.0 * part.radius;
          m.scale.z = part.height;
          break;
        case ShapeType::Capsule: {
          m.type = Marker::CYLINDER;
          m.scale.x = m.scale.y = 2.0 * part.radius;
          m.scale.z = part.height;
          for (int end = -1; end <= 1; end += 2) {
            Marker cap = makeMarker("obstacles", id++, Marker::SPHERE, frame_id, stamp);
            cap.color = m.color;
            Frame cf = f;
            cf.p = f * Eigen::Vector3d(0, 0, 0.5 * end * part.height);
            cap.pose = toPose(cf);
            cap.scale.x = cap.scale.y = cap.scale.z = 2.0 * part.radius;
            out.markers.push_back(cap);
          }
          break;
        }
        case ShapeType::Convex: {
          m.type = Marker::TRIANGLE_LIST;
          for (int idx : convexHullTriangles(part.vertices)) m.points.push_back(toPoint(part.vertices[idx]));
          break;
        }
      }
      out.markers.push_back(m);
    }
    // Name label above the obstacle.
    Marker label = makeMarker("obstacle_names", id++, Marker::TEXT_VIEW_FACING, frame_id, stamp);
    label.pose.position = toPoint(pose.p + Eigen::Vector3d(0, 0, o.boundingRadius() + 0.02));
    label.scale.z = 0.02;
    label.color = MarkerColors::rgba(1, 1, 1, 0.9f);
    label.text = o.name;
    out.markers.push_back(label);
  }
}

void addWitnessMarkers(const ClearanceArray& c, double margin, visualization_msgs::MarkerArray& out) {
  Marker lines = makeMarker("witness", 0, Marker::LINE_LIST, c.header.frame_id, c.header.stamp);
  lines.scale.x = 0.0015;
  lines.color = MarkerColors::rgba(1, 1, 1, 1);
  for (const auto& p : c.clearances) {
    if (p.culled) continue;
    const std_msgs::ColorRGBA col = clearanceColor(p.distance, margin);
    lines.points.push_back(p.point_on_body);
    lines.points.push_back(p.point_on_obstacle);
    lines.colors.push_back(col);
    lines.colors.push_back(col);
  }
  if (lines.points.empty()) lines.action = Marker::DELETE;
  out.markers.push_back(lines);
  Marker text = makeMarker("min_clearance", 0, Marker::TEXT_VIEW_FACING, c.header.frame_id, c.header.stamp);
  if (c.min_index >= 0 && c.min_index < static_cast<int>(c.clearances.size())) {
    const Clearance& m = c.clearances[c.min_index];
    char buf[96];
    std::snprintf(buf, sizeof(buf), "%.1f mm to %s", 1000.0 * m.distance, m.obstacle.c_str());
    text.text = buf;
    text.pose.position = m.point_on_body;
    text.pose.position.z += 0.03;
    text.scale.z = 0.018;
    text.color = clearanceColor(m.distance, margin);
  } else {
    text.action = Marker::DELETE;
  }
  out.markers.push_back(text);
}

}  // namespace continuum_avoidance
