#pragma once
/// \file piece_motion.h
/// \brief How far a convex body piece (body_cover.h) can have moved between two configurations: a bound used by the
/// tracker's post-check to prove pairs clear without a narrow-phase query (added for the tracker; the distance code
/// itself is unchanged).

#include "continuum_avoidance/core/body_cover.h"

namespace continuum_avoidance {

/// \brief Upper bound [m] on the Hausdorff distance between the same piece in two configurations (`from`, `to`).
///
/// A piece is the hull of its two end polygons, vertex j of polygon e at c_e + R (cos psi_j e1_e + sin psi_j e2_e).
/// Matching vertices move by at most |dc_e| + |dR| + R_from sqrt(|de1_e|^2 + |de2_e|^2) (Cauchy-Schwarz on the
/// (cos, sin) pair); every point of one hull is a convex combination of its vertices, and the same combination of
/// the matching vertices of the other hull is within that distance, so the hulls are within the maximum over the
/// vertices of each other. A signed distance between convex sets (separation or penetration depth) changes by at
/// most the Hausdorff distance by which one of them moves, so d(to) >= d(from) - bound. A relative 1e-12 covers the
/// rounding of the vertex coordinates.
double pieceDisplacementBound(const BodyPiece& from, const BodyPiece& to);

}  // namespace continuum_avoidance
