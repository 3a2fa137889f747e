#include "models/grasp_transfer.h"

#include <cmath>

namespace engram::models {
namespace {

// Normals closer than this to vertical have no usable azimuth.
const double kMinHorizontal = std::sin(20.0 * M_PI / 180.0);

}  // namespace

StatusOr<ObjectTableFrame> ComputeObjectTableFrame(
    const perception::PointCloud& cloud, const Eigen::Vector3d& table_normal,
    const perception::GoodParams& params) {
  ObjectTableFrame frame;
  ASSIGN_OR_RETURN(frame.good,
                   perception::ComputeTableGood(cloud, table_normal, params));
  frame.X_TW.matrix() = frame.good.transform;
  frame.X_WT = frame.X_TW.inverse(Eigen::Isometry);
  return frame;
}

Eigen::Matrix3d AzimuthTurn(const Eigen::Vector3d& n_T_template,
                            const Eigen::Vector3d& n_T_target) {
  const Eigen::Vector2d h_template = n_T_template.head<2>();
  const Eigen::Vector2d h_target = n_T_target.head<2>();
  if (h_template.norm() < kMinHorizontal || h_target.norm() < kMinHorizontal) {
    return Eigen::Matrix3d::Identity();
  }
  const double angle = std::atan2(h_target.y(), h_target.x()) -
                       std::atan2(h_template.y(), h_template.x());
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

perception::Pose TransferGrasp(const GraspTemplate& t,
                               const ObjectTableFrame& target,
                               const Eigen::Vector3d& p_WK,
                               const Eigen::Vector3d& n_WK,
                               bool align_about_table_normal) {
  const Eigen::Matrix3d R_TW = target.X_TW.linear();
  const Eigen::Vector3d p_TK = target.X_TW * p_WK;
  const Eigen::Vector3d n_TK = R_TW * n_WK;
  Eigen::Matrix3d R_turn = Eigen::Matrix3d::Identity();
  if (align_about_table_normal) R_turn = AzimuthTurn(t.key_normal_T, n_TK);
  Eigen::Isometry3d X_TG = Eigen::Isometry3d::Identity();
  X_TG.linear() = R_turn * t.X_TG.orientation.toRotationMatrix();
  X_TG.translation() = p_TK + R_turn * (t.X_TG.position - t.key_point_T);
  return perception::Pose::FromIsometry(target.X_WT * X_TG);
}

}  // namespace engram::models
