// Grasp checks: whether a transferred grasp can be executed.
//
// A grasp that matches well may still be useless: its open fingers may reach
// through the table the object stands on, or the arm may not reach its pose.
// These checks run on every transferred pose before a plan returns it. The
// table check may repair a pose by moving it back along its approach axis;
// the workspace check (Workspace::Contains, declared with Workspace in
// models/grasp_memory.h) only accepts or rejects.
//
// Plain values and pure functions: thread-safe.
#ifndef ENGRAM_MODELS_GRASP_CHECKS_H_
#define ENGRAM_MODELS_GRASP_CHECKS_H_

#include <Eigen/Core>
#include <optional>

#include "models/grasp_memory.h"
#include "perception/point_cloud.h"
#include "perception/pose.h"

namespace engram::models {

/// The table plane: the points p with p.dot(up) == height.
struct TablePlane {
  /// The table's unit up direction in W.
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  double height = 0.0;
};

/// The plane with normal `table_normal` through the lowest point of `cloud`
/// along it (the object stands on the table). For an empty cloud the height
/// is +infinity. @pre table_normal is finite and non-zero.
TablePlane TablePlaneUnder(const perception::PointCloud& cloud,
                           const Eigen::Vector3d& table_normal);

/// Height above `table` of the lowest point of the open fingers `f` of the
/// end effector at X_WG (negative when they reach below it), metres.
double LowestFingerHeight(const perception::Pose& X_WG, const TablePlane& table,
                          const FingerGeometry& f);

/// The table check's verdict on one pose.
enum class TableCheck {
  /// The fingers clear the table by `table_clearance`.
  kClear,
  /// They did not, and the pose was moved back along its approach.
  kBackedOff,
  /// They do not, and backing off cannot fix it (the approach is not at
  /// least 30 degrees downwards, or it would take more than
  /// `max_table_backoff`).
  kBelowTable,
};

struct TableCheckResult {
  TableCheck check = TableCheck::kClear;
  /// The pose to command: the input, moved back when kBackedOff.
  perception::Pose X_WG;
};

/// The table check of GraspParams::check_table on X_WG (uses `fingers`,
/// `table_clearance`, `max_table_backoff` and `approach_axis_G`; ignores
/// `check_table` itself).
TableCheckResult CheckTable(const perception::Pose& X_WG,
                            const TablePlane& table, const GraspParams& params);

/// Every check of a plan on a transferred pose, in order: the table check
/// (when params.check_table), then the workspace (when given).
enum class GraspVerdict { kAccepted, kBelowTable, kOutsideWorkspace };

struct CheckedGrasp {
  GraspVerdict verdict = GraspVerdict::kAccepted;
  /// Whether the table check moved the pose back (also when the moved pose
  /// then fell outside the workspace).
  bool backed_off = false;
  /// The pose to command (moved back when backed_off).
  perception::Pose X_WG;
};

CheckedGrasp CheckGrasp(const perception::Pose& X_WG, const TablePlane& table,
                        const std::optional<Workspace>& workspace,
                        const GraspParams& params);

}  // namespace engram::models

#endif  // ENGRAM_MODELS_GRASP_CHECKS_H_
