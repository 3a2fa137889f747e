// Grasp transfer: moving a taught grasp onto a new object.
//
// A template keeps the end-effector pose X_TG in its object's table frame T
// (table-frame GOOD's frame, perception/good.h), so it does not depend on
// where the object stood. Transfer re-anchors that pose at the key point
// matched on the target: the template's offset from its own key point,
// applied at the matched point in the target's table frame T', optionally
// turned about the table normal so that the two key-point normals share
// their azimuth (spin images are blind to rotation about the normal), and
// brought into the request's frame W.
//
// Plain values and pure functions: thread-safe.
#ifndef ENGRAM_MODELS_GRASP_TRANSFER_H_
#define ENGRAM_MODELS_GRASP_TRANSFER_H_

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/status.h"
#include "models/grasp_memory.h"
#include "perception/good.h"
#include "perception/point_cloud.h"
#include "perception/pose.h"

namespace engram::models {

/// The table frame T of an object's cloud in frame W, with the table-frame
/// GOOD it came from.
struct ObjectTableFrame {
  perception::GoodDescriptor good;
  /// T in W, and its inverse.
  Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_TW = Eigen::Isometry3d::Identity();
};

/// The table frame of `cloud` (in W; `table_normal` the table's up direction
/// in W). Errors are ComputeTableGood's (InvalidArgument for a cloud it
/// rejects).
StatusOr<ObjectTableFrame> ComputeObjectTableFrame(
    const perception::PointCloud& cloud, const Eigen::Vector3d& table_normal,
    const perception::GoodParams& params);

/// The azimuth turn about T's z axis (the table normal) that takes the
/// template's key-point normal `n_T_template` onto the target's `n_T_target`
/// (both in their table frames): the identity when either normal is within
/// 20 degrees of vertical, where the azimuth is meaningless.
Eigen::Matrix3d AzimuthTurn(const Eigen::Vector3d& n_T_template,
                            const Eigen::Vector3d& n_T_target);

/// X_WG: template `t`'s grasp re-anchored at the target's key point p_WK
/// (with its unit normal n_WK) on the object whose table frame is `target`.
/// With `align_about_table_normal` the pose is turned by AzimuthTurn.
/// @pre t passes ValidateTemplate; p_WK and n_WK are finite.
perception::Pose TransferGrasp(const GraspTemplate& t,
                               const ObjectTableFrame& target,
                               const Eigen::Vector3d& p_WK,
                               const Eigen::Vector3d& n_WK,
                               bool align_about_table_normal);

}  // namespace engram::models

#endif  // ENGRAM_MODELS_GRASP_TRANSFER_H_
