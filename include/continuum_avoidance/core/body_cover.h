#pragma once
/// \file body_cover.h
/// \brief The convex cover of the robot body used by the distance queries: k convex pieces per segment, each
/// containing its part of the exact tube.
///
/// ## The exact tube
/// Segment j's body is the union, over arc lengths sigma in [0, L], of the disks of radius r (the segment's
/// disk_radius) centred on the backbone and perpendicular to it; the tip has a flat end (no cap).
///
/// ## The pieces
/// A segment of length L bent by theta is cut into k sub-arcs of equal length l = L / k, each bent by
/// alpha = theta / k about a circle of radius rho = L / theta. Piece i is the convex hull of two regular m-gons
/// (m = polygon_sides), one in the plane of each end disk of sub-arc i (arc fractions i/k and (i+1)/k), centred on
/// the backbone and circumscribing a disk of the GROWN radius
///
///     r' = (rho + r) / cos(alpha / 2) - rho = r + (L / theta + r) (sec(theta / 2k) - 1)      (r' = r at theta = 0),
///
/// i.e. the polygon's vertices are at distance R' = r' / cos(pi / m) from the centre. The pieces are therefore flat
/// at the tip (the last piece ends in the tip disk's plane) and at the base.
///
/// ## Why each piece contains its sub-tube (proof)
/// The polygons contain the grown disks D0', D1' (a regular m-gon circumscribed about a disk contains it), so it is
/// enough that hull(D0', D1') contains the sub-tube. Use cylindrical coordinates (R, beta, z) about the axis of the
/// sub-arc's circle (the line through its centre of curvature, normal to the bending plane): the backbone is
/// R = rho, z = 0, beta in [0, alpha]; the disk at beta is {(rho + a, beta, z) : a^2 + z^2 <= r^2}; the end disks
/// lie in the half-planes beta = 0 and beta = alpha. Take a point X = (rho + a, beta, z) of the sub-tube. For any
/// R0, the points P0 = (R0, 0, z) and P1 = (R0, alpha, z) span a chord whose point at angle beta is at radial
/// distance R0 cos(alpha/2) / cos(beta - alpha/2). Choosing R0 = (rho + a) cos(beta - alpha/2) / cos(alpha/2) puts X
/// on the chord P0P1, so X is in the hull as soon as P0 in D0' and P1 in D1', i.e. (R0 - rho)^2 + z^2 <= r'^2.
/// With c = cos(alpha/2) and g = cos(beta - alpha/2) in [c, 1], R0 - rho = (rho + a) g / c - rho is affine in g, so
/// its square is convex in g and the worst case is an end of [c, 1]: g = c gives a^2 + z^2 <= r^2 <= r'^2; g = 1
/// gives (e + a / c)^2 + z^2 with e = rho (1/c - 1) >= 0, which over the disk a^2 + z^2 <= r^2 is largest at
/// a = r, z = 0 (the function e^2 + r^2 + 2 e a / c + a^2 (1/c^2 - 1) increases with a), where it equals
/// (e + r/c)^2 = r'^2. Hence X is in the piece. The argument needs alpha < pi (c > 0): theta <= theta_max <= pi
/// and k >= 2 give alpha <= pi/2. At theta = 0 the piece is a prism about the straight cylinder (r' = r).
/// Floating-point rounding of the vertices (~1e-16 m) is the only slack.
///
/// ## Over-approximation
/// A piece exceeds its sub-tube by at most about R' - r at its end corners and 2 rho (1 - cos(alpha/2)) +
/// (R' - r') on the inner side of the bend (the chord between the inner end points); both fall as 1/k^2 and
/// 1/m^2. bench_distance prints the measured maximum for each (k, m) (the table behind the defaults), and the tests
/// check it against the exact tube by dense sampling.
///
/// ## Gradients
/// A vertex of piece i is x = c(f) + R'(theta) (cos psi_j e1(f) + sin psi_j e2(f)): a point fixed in the cross-
/// section frame at arc fraction f, at a distance that depends on theta. Its derivative is the cross-section
/// frame's velocity (segmentLocalFrame derivatives, propagated through the proximal segments) plus the radial term
/// dR'/dtheta dtheta/dq. Note that R' - r grows linearly with theta (the sagitta is linear in the curvature), so
/// R'(u, v) has a cone point at the straight pose: there the gradient uses phi = 0 (a subgradient, bounded by
/// L / (8 k^2) per rad, about 0.19 mm/rad at k = 10).

#include <Eigen/Core>
#include <vector>

#include "continuum_avoidance/core/kinematics.h"

namespace continuum_avoidance {

/// \brief One end polygon of a piece (world frame).
struct CrossSection {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();   ///< centre on the backbone [m]
  Eigen::Vector3d e1 = Eigen::Vector3d::UnitX(); ///< cross-section x axis (unit)
  Eigen::Vector3d e2 = Eigen::Vector3d::UnitY(); ///< cross-section y axis (unit)
};

/// \brief One convex piece of the body for the current configuration.
struct BodyPiece {
  int segment = 0;           ///< segment index
  int index = 0;             ///< piece index within its segment (0 .. k-1)
  double f0 = 0.0, f1 = 1.0; ///< arc fractions of the two end disks within the segment
  CrossSection cs[2];        ///< end polygons at f0 and f1
  double R = 0.0;            ///< [m] polygon circumradius R' = r' / cos(pi/m)
  double dR_dtheta = 0.0;    ///< [m/rad] dR'/dtheta of the segment
  Eigen::Vector3d sphere_c = Eigen::Vector3d::Zero();  ///< bounding sphere centre [m]: the chord's midpoint
  double sphere_r = 0.0;     ///< bounding sphere radius [m] (pieceSphereRadius())
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< unit chord direction (cs[0].c toward cs[1].c)
  double half_length = 0.0;  ///< [m] half length of the bounding cylinder (pieceCylinderDistance())
};

/// \brief Radius [m] of a sphere about the midpoint of the piece's chord that contains the piece: with h the half
/// chord and w_a = c_a - midpoint, max over the two polygons a of sqrt(h^2 + R'^2 + 2 R' |w_a projected onto polygon
/// a's plane|), which bounds every vertex (hence their hull), plus a rounding slack (1e-12 relative + 1e-12 m).
/// About sqrt(h^2 + R'^2) (the chord is all but normal to the end disks): 33.0-34.3 mm for the prototype's pieces at
/// the default cover over theta in [0, 2], against 39.7-40.2 mm for h + R', so the broad phase culls more pairs.
/// BodyCover::update() sets it once per segment (congruent sub-arcs) and from this function for the last piece.
double pieceSphereRadius(const BodyPiece& p);

/// \brief Half length [m] of the piece's bounding cylinder (pieceCylinderDistance()): h + R' max_a |n_a x axis| plus
/// the same rounding slack, from the piece's own frames (`axis` must be set).
double pieceHalfLength(const BodyPiece& p);

/// \brief A lower bound of the distance [m] from point x to the piece (0 inside): the distance from x to the solid
/// cylinder about the chord (centre sphere_c, unit axis `axis`) of radius R' and half length `half_length` =
/// h + R' max_a |n_a x axis| (h the half chord, n_a polygon a's normal). The cylinder holds the piece: a vertex
/// c_a + R' e of polygon a (e a unit vector normal to n_a, c_a = sphere_c -/+ h axis) is at most R' from the chord's
/// line and its axial offset from c_a is R' |e . axis| <= R' |n_a x axis|. Much tighter than the sphere along the
/// axis (half length 7.5-10.8 mm against a 33-34 mm sphere radius for the prototype's pieces at the default cover).
double pieceCylinderDistance(const BodyPiece& p, const Eigen::Vector3d& x);

/// \brief Grown disk radius r' [m] of a segment of length L [m], disk radius r [m], bent by theta [rad], cut into k
/// pieces (the formula above), and its derivative with respect to theta (if non-null). Finite for theta in
/// [0, pi], k >= 2.
double grownRadius(double r, double L, int k, double theta, double* dr_dtheta = nullptr);

/// \brief Reference (slow) distance [m] from point x (world) to the EXACT tube of the configuration in `data`: the
/// minimum over arc lengths of the distance to the disk there (0 inside). Dense sampling (`samples` per segment)
/// then golden-section refinement; for tests and the cover-accuracy benchmark, not for the control loop.
double exactTubeDistance(const RobotModel& model, const KinematicsData& data, const Eigen::Vector3d& x,
                         int samples = 400);

/// \brief The support function of one piece (hull of its two polygons), for gjk::distance(). Support ids are
/// polygon * m + vertex (polygon 0 at f0, 1 at f1).
struct PieceShape {
  const BodyPiece* piece = nullptr;
  const double* cos_psi = nullptr;  ///< m unit-polygon vertex directions
  const double* sin_psi = nullptr;
  int m = 0;
  /// \brief Last support vertex of each polygon (-1: none yet). A query's successive directions are close, so
  /// support() hill-climbs from there (exact: the vertex value on a regular polygon is unimodal around it) instead
  /// of locating the vertex by angle. Per-query state: take a fresh PieceShape (BodyCover::shape()) per query.
  mutable int hint[2] = {-1, -1};
  /// \brief A vertex maximising d . x (exact).
  int support(const Eigen::Vector3d& d, Eigen::Vector3d& out) const;
  Eigen::Vector3d center() const { return piece->sphere_c; }
  /// \brief World position of the vertex with support id `id`.
  Eigen::Vector3d vertex(int id) const;
};

/// \brief The k pieces per segment of the whole body, rebuilt per configuration (no allocation after construction).
class BodyCover {
 public:
  /// \brief k = pieces per segment (>= 2), m = polygon sides (>= 3); throws std::invalid_argument otherwise.
  BodyCover(const RobotModel& model, int k, int m);
  int piecesPerSegment() const { return k_; }
  int polygonSides() const { return m_; }
  int numPieces() const { return static_cast<int>(pieces_.size()); }
  /// \brief Rebuilds every piece for the configuration in `data` (after forwardKinematics*()).
  void update(const RobotModel& model, const KinematicsData& data);
  const BodyPiece& piece(int i) const { return pieces_[i]; }
  PieceShape shape(int i) const { return PieceShape{&pieces_[i], cos_.data(), sin_.data(), m_}; }
  /// \brief Unit polygon vertex direction j in the cross-section frame.
  double cosPsi(int j) const { return cos_[j]; }
  double sinPsi(int j) const { return sin_[j]; }

 private:
  int k_, m_;
  std::vector<BodyPiece> pieces_;
  std::vector<double> cos_, sin_;
};

}  // namespace continuum_avoidance
