#include "continuum_avoidance/core/piece_motion.h"

#include <algorithm>
#include <cmath>

namespace continuum_avoidance {

double pieceDisplacementBound(const BodyPiece& from, const BodyPiece& to) {
  double m = 0.0;
  for (int e = 0; e < 2; ++e) {
    const CrossSection &a = from.cs[e], &b = to.cs[e];
    m = std::max(m, (b.c - a.c).norm() + from.R * std::sqrt((b.e1 - a.e1).squaredNorm() + (b.e2 - a.e2).squaredNorm()));
  }
  const double scale = 1.0 + from.cs[0].c.norm() + from.cs[1].c.norm() + to.cs[0].c.norm() + to.cs[1].c.norm() + to.R;
  return m + std::abs(to.R - from.R) + 1e-12 * scale;
}

}  // namespace continuum_avoidance
