// Marker building: hull triangles, body markers at the kinematic positions, colours by clearance.
#include <gtest/gtest.h>

#include <random>

#include "continuum_avoidance/ros/conversions.h"
#include "continuum_avoidance/ros/markers.h"
#include "test_util.h"

namespace continuum_avoidance {
namespace {

TEST(Markers, HullTrianglesAreOutwardFacesOfTheHull) {
  std::mt19937 rng(5);
  std::normal_distribution<double> N(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Eigen::Vector3d> pts;
    for (int i = 0; i < 12; ++i) pts.emplace_back(N(rng), N(rng), N(rng));
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& p : pts) c += p;
    c /= pts.size();
    const std::vector<int> tri = convexHullTriangles(pts);
    ASSERT_GE(tri.size(), 12u);  // a closed hull of points in general position has >= 4 faces
    ASSERT_EQ(tri.size() % 3, 0u);
    for (size_t t = 0; t < tri.size(); t += 3) {
      const Eigen::Vector3d a = pts[tri[t]], b = pts[tri[t + 1]], d = pts[tri[t + 2]];
      const Eigen::Vector3d n = (b - a).cross(d - a).normalized();
      EXPECT_LT(n.dot(c - a), 0.0) << "inward-facing triangle";
      for (const auto& p : pts) EXPECT_LE(n.dot(p - a), 1e-9) << "a point lies outside a face";
    }
  }
  EXPECT_TRUE(convexHullTriangles({Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()}).empty());
}

TEST(Markers, BodyMarkersFollowTheKinematics) {
  const RobotModel m = test::prototype();
  KinematicsData d(m);
  std::mt19937 rng(7);
  const Eigen::VectorXd q = test::randomConfiguration(m, rng);
  forwardKinematics(m, d, q, false);
  std::vector<Frame> disks(m.numDisks());
  diskFrames(m, d, disks);
  visualization_msgs::MarkerArray arr;
  addBodyMarkers(m, d, "world", ros::Time(1.0), 50, arr);
  int n_disks = 0, n_tendons = 0;
  for (const auto& mk : arr.markers) {
    EXPECT_EQ(mk.header.frame_id, "world");
    if (mk.ns == "disks" && mk.id < m.numDisks()) {
      ++n_disks;
      EXPECT_TRUE(test::expectNear(fromPoint(mk.pose.position), disks[mk.id].p, 1e-12));
      EXPECT_NEAR(mk.scale.x, 2.0 * m.segment(m.diskSegment(mk.id)).disk_radius, 1e-12);
      EXPECT_NEAR(mk.color.b, MarkerColors::disk().b, 1e-6);
    } else if (mk.ns == "tendons") {
      ++n_tendons;
      const int seg = m.tendonSegment(mk.id);
      // Each tendon point sits at the hole radius from its disk's centre, in the disk's plane.
      for (size_t j = 1; j < mk.points.size(); ++j) {
        const Frame& f = disks[j - 1];
        const Eigen::Vector3d local = f.R.transpose() * (fromPoint(mk.points[j]) - f.p);
        EXPECT_NEAR(local.z(), 0.0, 1e-12);
        EXPECT_NEAR(local.head<2>().norm(), m.segment(seg).tendon_hole_radius, 1e-12);
      }
      int last = 0;
      for (int i = 0; i < m.numDisks(); ++i)
        if (m.diskSegment(i) <= seg) last = i + 1;
      EXPECT_EQ(static_cast<int>(mk.points.size()), last + 1);
    } else if (mk.ns == "backbone") {
      ASSERT_EQ(mk.points.size(), 50u);
      EXPECT_TRUE(test::expectNear(fromPoint(mk.points.back()), d.tip().p, 1e-12));
    }
  }
  EXPECT_EQ(n_disks, m.numDisks());
  EXPECT_EQ(n_tendons, m.numTendons());
}

TEST(Markers, ClearanceColours) {
  const double margin = 0.005;
  const auto at = clearanceColor(0.004, margin);
  EXPECT_EQ(at.r, 1.0f);
  EXPECT_EQ(at.g, 0.0f);
  const auto far = clearanceColor(0.1, margin);
  EXPECT_EQ(far.g, 1.0f);
  EXPECT_EQ(far.r, 0.0f);
  // Monotone: from red to green as the clearance grows.
  double prev = -1.0;
  for (double d = 0.0; d < 0.03; d += 0.001) {
    const auto c = clearanceColor(d, margin);
    const double s = c.g - c.r;
    EXPECT_GE(s, prev - 1e-6);
    prev = s;
  }
}

TEST(Markers, ObstacleMarkersOnePerPartAndWitnessLinesSkipCulled) {
  Obstacle o;
  o.name = "window";
  o.composite = true;
  for (int i = 0; i < 4; ++i) {
    ConvexPart p;
    p.type = ShapeType::Box;
    p.size = Eigen::Vector3d(0.1, 0.1, 0.1);
    p.pose.p = Eigen::Vector3d(0.2 * i, 0, 0);
    o.parts.push_back(p);
  }
  visualization_msgs::MarkerArray arr;
  addObstacleMarkers({o}, 0.0, "world", ros::Time(1.0), arr);
  int boxes = 0;
  for (const auto& mk : arr.markers) boxes += mk.ns == "obstacles" && mk.type == visualization_msgs::Marker::CUBE;
  EXPECT_EQ(boxes, 4);
  ClearanceArray c;
  c.header.frame_id = "world";
  c.clearances.resize(3);
  c.clearances[0].distance = 0.01;
  c.clearances[1].distance = 0.2;
  c.clearances[1].culled = true;
  c.clearances[2].distance = 0.004;
  c.min_index = 2;
  visualization_msgs::MarkerArray w;
  addWitnessMarkers(c, 0.005, w);
  ASSERT_FALSE(w.markers.empty());
  EXPECT_EQ(w.markers[0].points.size(), 4u);  // two non-culled pairs, two points each
  EXPECT_EQ(w.markers[0].colors[2].r, 1.0f);  // the pair inside the margin is red
}

}  // namespace
}  // namespace continuum_avoidance
