#include "perception/detection_params.h"

#include <cmath>

namespace engram::perception {

double DepthNoise(double range) {
  const double d = range - 0.4;
  return 0.0012 + 0.0019 * d * d;
}

Status ValidateDetectionParams(const DetectionParams& p) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  auto non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  auto angle = [](double v) { return std::isfinite(v) && v > 0.0 && v < 90.0; };
  if (!non_negative(p.min_range) || !positive(p.max_range) ||
      p.max_range <= p.min_range) {
    return InvalidArgumentError(
        "min_range, max_range: need 0 <= min_range < max_range");
  }
  if (p.cell_size < 1 || p.cell_size > 16) {
    return InvalidArgumentError("cell_size: must be in 1..16");
  }
  if (p.link_window < 1 || p.link_window > 8) {
    return InvalidArgumentError("link_window: must be in 1..8");
  }
  if (p.normal_step < 1 || p.normal_step > 16) {
    return InvalidArgumentError("normal_step: must be in 1..16");
  }
  if (!positive(p.max_depth_change)) {
    return InvalidArgumentError("max_depth_change: must be positive");
  }
  if (!positive(p.voxel_size)) {
    return InvalidArgumentError("voxel_size: must be positive");
  }
  if (!positive(p.normal_radius)) {
    return InvalidArgumentError("normal_radius: must be positive");
  }
  if (!angle(p.plane_angle_deg)) {
    return InvalidArgumentError("plane_angle_deg: must be in (0, 90)");
  }
  if (!positive(p.plane_distance)) {
    return InvalidArgumentError("plane_distance: must be positive");
  }
  if (p.ransac_iterations < 1) {
    return InvalidArgumentError("ransac_iterations: must be at least 1");
  }
  if (p.min_table_nodes < 3) {
    return InvalidArgumentError("min_table_nodes: must be at least 3");
  }
  if (p.up && (!p.up->allFinite() || p.up->norm() < 1e-9)) {
    return InvalidArgumentError("up: must be a finite non-zero vector");
  }
  if (!angle(p.max_table_tilt_deg)) {
    return InvalidArgumentError("max_table_tilt_deg: must be in (0, 90)");
  }
  if (!non_negative(p.min_height) || !positive(p.max_height) ||
      p.max_height <= p.min_height) {
    return InvalidArgumentError(
        "min_height, max_height: need 0 <= min_height < max_height");
  }
  if (!non_negative(p.hull_margin)) {
    return InvalidArgumentError("hull_margin: must be non-negative");
  }
  if (!positive(p.cluster_distance)) {
    return InvalidArgumentError("cluster_distance: must be positive");
  }
  if (!angle(p.smoothness_angle_deg)) {
    return InvalidArgumentError("smoothness_angle_deg: must be in (0, 90)");
  }
  if (!angle(p.patch_angle_deg)) {
    return InvalidArgumentError("patch_angle_deg: must be in (0, 90)");
  }
  if (!non_negative(p.color_distance)) {
    return InvalidArgumentError("color_distance: must be non-negative");
  }
  if (!angle(p.concavity_tolerance_deg)) {
    return InvalidArgumentError("concavity_tolerance_deg: must be in (0, 90)");
  }
  if (!angle(p.boundary_continuity_deg)) {
    return InvalidArgumentError("boundary_continuity_deg: must be in (0, 90)");
  }
  if (!positive(p.boundary_band)) {
    return InvalidArgumentError("boundary_band: must be positive");
  }
  if (!non_negative(p.min_object_height) ||
      p.min_object_height < p.min_height) {
    return InvalidArgumentError(
        "min_object_height: must be at least min_height");
  }
  if (!non_negative(p.min_object_width)) {
    return InvalidArgumentError("min_object_width: must be non-negative");
  }
  if (!non_negative(p.min_part_width)) {
    return InvalidArgumentError("min_part_width: must be non-negative");
  }
  if (!non_negative(p.support_height)) {
    return InvalidArgumentError("support_height: must be non-negative");
  }
  if (p.viewpoint && !p.viewpoint->allFinite()) {
    return InvalidArgumentError("viewpoint: must be finite");
  }
  if (!non_negative(p.part_gap)) {
    return InvalidArgumentError("part_gap: must be non-negative");
  }
  if (p.min_object_points < 1) {
    return InvalidArgumentError("min_object_points: must be at least 1");
  }
  return OkStatus();
}

}  // namespace engram::perception
