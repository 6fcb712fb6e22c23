#pragma once
/// \file markers.h
/// \brief rviz marker building: the body (disks, backbone, tendons) from the kinematics, obstacles, witness lines
/// coloured by distance, the target path, the tip trail and a status text. All markers are in `frame_id` (the world
/// frame) and carry stable namespaces and ids, so that a new array replaces the previous one.

#include <std_msgs/ColorRGBA.h>
#include <visualization_msgs/MarkerArray.h>

#include <Eigen/Core>
#include <deque>
#include <string>
#include <vector>

#include <continuum_avoidance/ClearanceArray.h>

#include "continuum_avoidance/core/kinematics.h"
#include "continuum_avoidance/core/obstacle.h"

namespace continuum_avoidance {

/// \brief Colours used by the markers (and checked by the rviz screenshot test).
struct MarkerColors {
  static std_msgs::ColorRGBA rgba(float r, float g, float b, float a);
  static std_msgs::ColorRGBA disk() { return rgba(0.10f, 0.35f, 1.00f, 1.0f); }      ///< robot disks: blue
  static std_msgs::ColorRGBA backbone() { return rgba(0.85f, 0.85f, 0.90f, 1.0f); }  ///< backbone: light grey
  static std_msgs::ColorRGBA tendon() { return rgba(0.95f, 0.85f, 0.20f, 1.0f); }    ///< tendons: yellow
  static std_msgs::ColorRGBA obstacle() { return rgba(1.00f, 0.45f, 0.00f, 0.85f); } ///< obstacles: orange
  static std_msgs::ColorRGBA path() { return rgba(0.20f, 0.90f, 0.30f, 1.0f); }      ///< target path: green
  static std_msgs::ColorRGBA trail() { return rgba(0.90f, 0.20f, 0.90f, 1.0f); }     ///< tip trail: magenta
  static std_msgs::ColorRGBA target() { return rgba(1.00f, 1.00f, 1.00f, 1.0f); }    ///< current target: white
};

/// \brief Colour of a clearance d [m]: red at or below the margin, through yellow, to green at 4 x margin and above.
std_msgs::ColorRGBA clearanceColor(double d, double margin);

/// \brief Body markers from the kinematics in `data` (after forwardKinematics): one flat cylinder per disk (ns
/// "disks"), the backbone line (ns "backbone", `backbone_samples` points), one line per tendon through its holes
/// (ns "tendons").
void addBodyMarkers(const RobotModel& model, const KinematicsData& data, const std::string& frame_id,
                    const ros::Time& stamp, int backbone_samples, visualization_msgs::MarkerArray& out);

/// \brief One marker per obstacle part (ns "obstacles"), at time t [s] of the obstacles' motion models. A convex
/// polytope is drawn as its hull (TRIANGLE_LIST).
void addObstacleMarkers(const std::vector<Obstacle>& obstacles, double t, const std::string& frame_id,
                        const ros::Time& stamp, visualization_msgs::MarkerArray& out);

/// \brief Witness lines of the non-culled pairs (ns "witness", LINE_LIST coloured per pair by clearanceColor) and
/// a text at the closest pair (ns "min_clearance").
void addWitnessMarkers(const ClearanceArray& clearances, double margin, visualization_msgs::MarkerArray& out);

/// \brief A line through `points` (LINE_STRIP) in namespace `ns` with colour `color` and width [m].
visualization_msgs::Marker lineStrip(const std::vector<Eigen::Vector3d>& points, const std::string& ns,
                                     const std_msgs::ColorRGBA& color, double width, const std::string& frame_id,
                                     const ros::Time& stamp);

/// \brief A view-facing text (ns "status") at `position` [m].
visualization_msgs::Marker textMarker(const std::string& text, const Eigen::Vector3d& position, double height,
                                      const std_msgs::ColorRGBA& color, const std::string& frame_id,
                                      const ros::Time& stamp);

/// \brief A DELETEALL marker (first in an array, so that markers of removed obstacles do not linger).
visualization_msgs::Marker deleteAllMarker(const std::string& frame_id);

/// \brief Triangles (3 vertex indices each) of the convex hull of `points` (brute force, O(n^4): for the small
/// vertex lists of obstacles, computed once).
std::vector<int> convexHullTriangles(const std::vector<Eigen::Vector3d>& points);

}  // namespace continuum_avoidance
