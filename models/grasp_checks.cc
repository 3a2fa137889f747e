#include "models/grasp_checks.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace engram::models {

bool Workspace::Contains(const Eigen::Vector3d& p_W) const {
  if (base_position && (p_W - *base_position).norm() > max_reach) return false;
  if (box_min && box_max) {
    if ((p_W.array() < box_min->array()).any() ||
        (p_W.array() > box_max->array()).any()) {
      return false;
    }
  }
  return true;
}

Status ValidateWorkspace(const Workspace& w) {
  if (w.base_position) {
    if (!w.base_position->allFinite()) {
      return InvalidArgumentError("workspace base_position is not finite");
    }
    if (!(w.max_reach >= 0.0) || !std::isfinite(w.max_reach)) {
      return InvalidArgumentError(
          "workspace max_reach must be non-negative and finite");
    }
  }
  if (w.box_min.has_value() != w.box_max.has_value()) {
    return InvalidArgumentError("workspace box needs both box_min and box_max");
  }
  if (w.box_min) {
    if (!w.box_min->allFinite() || !w.box_max->allFinite()) {
      return InvalidArgumentError("workspace box is not finite");
    }
    if ((w.box_min->array() > w.box_max->array()).any()) {
      return InvalidArgumentError("workspace box_min exceeds box_max");
    }
  }
  return OkStatus();
}

TablePlane TablePlaneUnder(const perception::PointCloud& cloud,
                           const Eigen::Vector3d& table_normal) {
  TablePlane table;
  table.up = table_normal.normalized();
  table.height = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& p : cloud.points) {
    table.height = std::min(table.height, p.dot(table.up));
  }
  return table;
}

double LowestFingerHeight(const perception::Pose& X_WG, const TablePlane& table,
                          const FingerGeometry& f) {
  const Eigen::Vector3d& up = table.up;
  const Eigen::Matrix3d R = X_WG.orientation.normalized().toRotationMatrix();
  const double x = std::abs(R.col(0).dot(up)) * f.half_width;
  const double y = std::abs(R.col(1).dot(up)) * f.half_span;
  const double along = R.col(2).dot(up);
  // The fingers span depths [tip - length, tip] along z_G.
  const double z = std::min(along * f.fingertip_depth,
                            along * (f.fingertip_depth - f.finger_length));
  return X_WG.position.dot(up) - table.height + z - x - y;
}

TableCheckResult CheckTable(const perception::Pose& X_WG,
                            const TablePlane& table,
                            const GraspParams& params) {
  TableCheckResult result;
  result.X_WG = X_WG;
  const double clearance =
      LowestFingerHeight(X_WG, table, params.fingers) - params.table_clearance;
  if (!(clearance < 0.0)) return result;
  // Back off along the approach when it points down enough for that to lift
  // the fingers.
  const Eigen::Vector3d a_W =
      X_WG.orientation.normalized() * params.approach_axis_G;
  const double down = -a_W.dot(table.up);
  const double backoff =
      down >= 0.5 ? -clearance / down : std::numeric_limits<double>::infinity();
  if (backoff > params.max_table_backoff) {
    result.check = TableCheck::kBelowTable;
    return result;
  }
  result.X_WG.position -= backoff * a_W;
  result.check = TableCheck::kBackedOff;
  return result;
}

CheckedGrasp CheckGrasp(const perception::Pose& X_WG, const TablePlane& table,
                        const std::optional<Workspace>& workspace,
                        const GraspParams& params) {
  CheckedGrasp checked;
  checked.X_WG = X_WG;
  if (params.check_table) {
    const TableCheckResult t = CheckTable(X_WG, table, params);
    if (t.check == TableCheck::kBelowTable) {
      checked.verdict = GraspVerdict::kBelowTable;
      return checked;
    }
    checked.backed_off = t.check == TableCheck::kBackedOff;
    checked.X_WG = t.X_WG;
  }
  if (workspace && !workspace->Contains(checked.X_WG.position)) {
    checked.verdict = GraspVerdict::kOutsideWorkspace;
  }
  return checked;
}

}  // namespace engram::models
