#pragma once
/// \file distance.h
/// \brief Signed distance between the bent robot body and convex obstacles (the paper's Section III-A), with its
/// gradient with respect to the configuration, and a bounding-sphere broad phase.
///
/// The body (the exact tube of disks perpendicular to the backbone) is covered per segment by k convex pieces that
/// each contain their part of the tube (body_cover.h says how). Distances are GJK on libccd conventions between a
/// piece and an obstacle part; overlapping pairs get a negative distance (penetration depth) from the core's EPA
/// (gjk::epa(); libccd's GJK+EPA, then MPR, as fallbacks), an upper bound of the depth within 1e-6 m. Every
/// reported distance is a lower bound of the exact tube's distance up to 1e-6 m, finite, never NaN; a result that
/// cannot be trusted is reported as a collision.
///
/// Speed paths (each exact within GJK's tolerance, doc/conventions.md "Distance performance 2"): a per-pair warm
/// start across queries (DistanceOptions::warm_start), GJK stopped at allPairs()' cut-off, and for cylinders exact
/// cap-plane / axis-segment shortcuts and GJK face / vertex closures against the curved rim.
///
/// This is a CONTRACT used by the tracker (tracker.h); the semantics below are what it relies on.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "continuum_avoidance/core/body_cover.h"

#include "continuum_avoidance/core/kinematics.h"
#include "continuum_avoidance/core/obstacle.h"

namespace continuum_avoidance {

struct PartShape;

/// \brief Options of the distance queries.
struct DistanceOptions {
  int pieces_per_segment = 10;     ///< convex pieces per segment (k, >= 2); default chosen from bench_distance
  int polygon_sides = 32;          ///< sides m of each piece's end polygons (>= 3); default chosen from bench_distance
                                   ///< (k = 10, m = 32: the cover exceeds the exact tube by <= 0.91 mm at theta = 2)
  double broad_phase_cutoff = 0.04; ///< [m] pairs whose bounding spheres (or GJK lower bound) are farther apart than
                                   ///< this are culled (the tracker culls at min(this, margin + candidate_cutoff
                                   ///< + 5 mm): 0.025 m at its defaults)
  int max_iterations = 64;         ///< GJK iteration cap
  double tolerance = 1e-9;         ///< [m] GJK convergence tolerance on the distance
  /// Per-pair warm start across queries: the evaluator keeps, for every (piece, obstacle, part), the search
  /// directions of GJK's last final simplex and rebuilds the next query's first simplex from fresh support points
  /// along them (consecutive queries of a tracker are close, so GJK then converges in about one iteration). A
  /// speed hint only: results are the same as cold starts up to GJK's tolerance. Off: every query starts cold (from
  /// the centres, or allPairs()' closed-form direction to the part, or for a cylinder its chord-to-axis direction),
  /// independent of history (benchmarks against other libraries).
  bool warm_start = true;
};

/// \brief Checks the options ("key: problem" per problem; empty if valid).
std::vector<std::string> validateDistanceOptions(const DistanceOptions& options);

/// \brief One (body piece, obstacle part) pair.
struct PairDistance {
  int piece = -1;     ///< piece index over the whole body (segment-major)
  int segment = -1;   ///< segment of the piece
  int obstacle = -1;  ///< obstacle index in the list given
  int part = -1;      ///< part index within the obstacle
  bool culled = false;  ///< broad phase: distance is only the bounding-sphere lower bound, no witness points
  bool trusted = true;  ///< false if GJK/EPA did not converge: then distance <= 0 (reported as in collision)
  double distance = 0.0;  ///< [m] signed: > 0 separation, < 0 penetration depth
  Eigen::Vector3d point_on_body = Eigen::Vector3d::Zero();      ///< [m] world, witness on the piece
  Eigen::Vector3d point_on_obstacle = Eigen::Vector3d::Zero();  ///< [m] world, witness on the obstacle part
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit, from the body toward the obstacle (both cases)
  Eigen::VectorXd gradient;  ///< d distance / d configuration (size 2n, in the chart requested), if requested
  double ddt = 0.0;          ///< [m/s] d distance / d t from the obstacle's velocity, if gradients were requested
};

/// \brief All pairs of one query, and the closest one.
struct DistanceResult {
  std::vector<PairDistance> pairs;  ///< one per (piece, obstacle, part), culled ones included
  double min_distance = 0.0;        ///< [m] minimum over all pairs (culled pairs contribute their lower bound)
  int min_pair = -1;                ///< index into pairs of the minimum, -1 if there are no obstacles
};

/// \brief The full-body distance query. Owns the body cover and every buffer; no allocation per query once the
/// number of pairs has been seen once. One evaluator must not be used from two threads at once (it caches the
/// pieces' cross-section derivatives per configuration).
class DistanceEvaluator {
 public:
  /// \brief Throws ConfigError ("distance options") if the options are invalid.
  DistanceEvaluator(const RobotModel& model, const DistanceOptions& options = DistanceOptions());

  const DistanceOptions& options() const { return options_; }
  /// \brief Total number of body pieces (n * k).
  int numPieces() const;

  /// \brief Rebuilds the body pieces for the configuration in `data` (after forwardKinematics*(); derivatives are
  /// needed if gradients will be requested).
  void setConfiguration(const RobotModel& model, const KinematicsData& data);

  /// \brief The body cover of the current configuration (pieces, polygons).
  const BodyCover& cover() const;

  /// \brief Forgets every pair's warm start (DistanceOptions::warm_start): the next queries start cold. Also done
  /// automatically when the obstacle list given changes (another vector, or another number of obstacles or parts).
  void clearWarmStart();

  /// \brief Bounding sphere (world) of piece i for the current configuration.
  void pieceBoundingSphere(int piece, Eigen::Vector3d& center, double& radius) const;

  /// \brief Exact narrow-phase signed distance of one pair at time t [s] (no culling). With `gradient`, also fills
  /// out.gradient (d/dq in `chart`) and out.ddt. `data` must be the KinematicsData given to setConfiguration().
  /// With options().warm_start, GJK starts from the pair's cached final simplex (see DistanceOptions::warm_start),
  /// or, if there is none, from `out`'s normal when `out` still holds the same pair's previous (separated) result
  /// (the result depends on either only within the GJK tolerance).
  void pairDistance(const RobotModel& model, KinematicsData& data, int piece, const std::vector<Obstacle>& obstacles,
                    int obstacle, int part, double t, bool gradient, Chart chart, PairDistance& out) const;

  /// \brief Every pair, with the broad phase: pairs whose bounding-sphere gap exceeds broad_phase_cutoff are culled
  /// (distance = that gap, a lower bound), and so are pairs whose gap between the piece's bounding cylinder
  /// (pieceCylinderDistance()) and the part's bounding sphere exceeds it, pairs whose closed-form bound (the piece's
  /// bounding sphere against a box, cylinder or capsule part) exceeds it, and pairs whose GJK lower bound exceeds it (GJK stops there:
  /// distance = that bound; gradient zero). Every pair with distance <= broad_phase_cutoff is exact. Fills `out`.
  void allPairs(const RobotModel& model, KinematicsData& data, const std::vector<Obstacle>& obstacles, double t,
                bool gradients, Chart chart, DistanceResult& out) const;

 private:
  /// Narrow phase of one pair against the placed part B; `hint` (optional) is a first GJK direction.
  void narrow(const RobotModel& model, KinematicsData& data, int piece, const PartShape& B,
              const Eigen::Vector3d& velocity, int obstacle, int part, bool gradient, Chart chart,
              const Eigen::Vector3d* hint, double stop_above, const std::vector<Obstacle>& obstacles,
              PairDistance& out) const;
  struct Impl;
  DistanceOptions options_;
  std::shared_ptr<Impl> impl_;
};

}  // namespace continuum_avoidance
