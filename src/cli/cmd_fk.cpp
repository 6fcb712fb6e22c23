// cr_cli fk: forward kinematics, tip Jacobian and tendon displacements of one configuration, as JSON.
#include <iostream>

#include "cli.h"
#include "continuum_avoidance/core/kinematics.h"
#include "continuum_avoidance/core/tendon_map.h"

namespace continuum_avoidance {
namespace cli {
namespace {

/// Loads --robot (default: the package's config/robot.yaml) and parses --q against it.
int runFk(const Args& args) {
  args.allowOnly({"robot", "q"});
  if (!args.positional().empty()) throw UsageError("unexpected argument '" + args.positional()[0] + "'");
  const RobotModel model = RobotModel::fromYamlFile(args.get("robot", packageDir() + "/config/robot.yaml"));
  const Eigen::VectorXd q = parseConfiguration(args, model);
  KinematicsData data(model);
  forwardKinematics(model, data, q, true);
  Eigen::Matrix<double, 3, Eigen::Dynamic> J(3, model.numJoints());
  tipJacobian(model, data, Chart::ThetaPhi, &J, nullptr);
  std::vector<Frame> disks(model.numDisks());
  diskFrames(model, data, disks);
  const TendonMap tendons(model);
  Eigen::VectorXd dl(tendons.numTendons());
  tendons.jointToActuator(q, dl);

  std::ostream& o = std::cout;
  o << "{\n  \"tip\": {\"position\": " << vec(data.tip().p) << ", \"rotation\": " << mat(data.tip().R) << "},\n";
  o << "  \"segment_ends\": [";
  for (int k = 0; k < model.numSegments(); ++k) o << (k ? ", " : "") << vec(data.seg[k].end.p);
  o << "],\n  \"disks\": [";
  for (size_t i = 0; i < disks.size(); ++i) o << (i ? ", " : "") << vec(disks[i].p);
  o << "],\n  \"jacobian_tip\": " << mat(J) << ",\n";
  o << "  \"tendon_displacements\": " << vec(dl) << "\n}\n";
  return 0;
}

const Registrar reg({"fk", "fk [--robot FILE] --q \"theta1 phi1 theta2 phi2 ...\"",
                     "tip pose, segment ends, disk centres, tip Jacobian (3 x 2n, d/dtheta, d/dphi) and tendon "
                     "length changes [m]; angles in rad",
                     runFk, {}});

}  // namespace
}  // namespace cli
}  // namespace continuum_avoidance
