#include "tools/grasp_bench/ray_cast_camera.h"

#include <cmath>
#include <cstdint>

namespace engram::grasp_bench {

using Eigen::Vector3d;

Status ValidateRayCastCamera(const datagen::DepthCameraParams& c,
                             const Eigen::Isometry3d& X_WC) {
  if (c.width < 1 || c.height < 1 || c.width > 8192 || c.height > 8192) {
    return InvalidArgumentError("camera.width/height must be 1..8192");
  }
  if (!(c.fx > 0.0) || !(c.fy > 0.0) || !std::isfinite(c.fx) ||
      !std::isfinite(c.fy) || !std::isfinite(c.cx) || !std::isfinite(c.cy)) {
    return InvalidArgumentError("camera intrinsics must be finite, fx, fy > 0");
  }
  if (!(c.min_depth >= 0.0) || !(c.max_depth > c.min_depth) ||
      !std::isfinite(c.max_depth)) {
    return InvalidArgumentError("camera.max_depth must exceed min_depth >= 0");
  }
  if (!(c.noise_coefficient >= 0.0) || !(c.disparity_step >= 0.0) ||
      !(c.baseline >= 0.0) || !std::isfinite(c.noise_coefficient) ||
      !std::isfinite(c.disparity_step) || !std::isfinite(c.baseline)) {
    return InvalidArgumentError(
        "camera noise_coefficient, baseline and disparity_step must be "
        "finite and >= 0");
  }
  const Eigen::Matrix3d R = X_WC.linear();
  if (!X_WC.matrix().allFinite() ||
      !(R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-6) ||
      R.determinant() < 0.0) {
    return InvalidArgumentError("X_WC is not a rigid transform");
  }
  return OkStatus();
}

perception::PointCloud SenseRayHits(const datagen::DepthCameraParams& camera,
                                    const Eigen::Isometry3d& X_WC,
                                    const RayHits& hits, Rng& rng,
                                    bool with_table) {
  const datagen::PixelRect& rect = hits.rect;
  const int w = rect.u1 - rect.u0;
  const int h = rect.v1 - rect.v0;
  perception::PointCloud cloud;
  if (w <= 0 || h <= 0) return cloud;
  const std::vector<double>& depth = hits.depth;
  const std::vector<int>& geom = hits.surface;
  // Pass 2: the sensor model, pixels in row-major order (the data
  // generator's order of noise draws).
  auto point_C = [&](int u, int v, double z) -> Vector3d {
    return CameraRay(camera, u, v) * z;
  };
  const double focal_baseline = camera.fx * camera.baseline;
  for (int v = rect.v0; v < rect.v1; ++v) {
    for (int u = rect.u0; u < rect.u1; ++u) {
      const size_t i = static_cast<size_t>(v - rect.v0) * w + (u - rect.u0);
      if (depth[i] < 0.0) continue;
      const bool on_object = hits.on_object[i] != 0;
      if (!on_object && !with_table) continue;
      // Incidence from the neighbours on the same geom (grazing surfaces
      // return nothing on a structured-light sensor).
      const int du =
          (u + 1 < rect.u1 && depth[i + 1] >= 0.0 && geom[i + 1] == geom[i])
              ? 1
              : ((u - 1 >= rect.u0 && depth[i - 1] >= 0.0 &&
                  geom[i - 1] == geom[i])
                     ? -1
                     : 0);
      const size_t below = i + static_cast<size_t>(w);
      const size_t above = i - static_cast<size_t>(w);
      const int dv =
          (v + 1 < rect.v1 && depth[below] >= 0.0 && geom[below] == geom[i])
              ? 1
              : ((v - 1 >= rect.v0 && depth[above] >= 0.0 &&
                  geom[above] == geom[i])
                     ? -1
                     : 0);
      const Vector3d p = point_C(u, v, depth[i]);
      if (du != 0 && dv != 0) {
        const size_t iu = static_cast<size_t>(static_cast<long>(i) + du);
        const size_t iv = static_cast<size_t>(static_cast<long>(i) +
                                              dv * static_cast<long>(w));
        const Vector3d pu = point_C(u + du, v, depth[iu]);
        const Vector3d pv = point_C(u, v + dv, depth[iv]);
        const Vector3d normal = (pu - p).cross(pv - p);
        if (normal.norm() > 0.0) {
          const double cos_incidence =
              std::abs(normal.normalized().dot(p.normalized()));
          if (cos_incidence < camera.min_incidence_cos) continue;
        }
      }
      double z = depth[i];
      if (camera.noise_coefficient > 0.0) {
        z += camera.noise_coefficient * z * z * rng.Normal();
      }
      if (camera.disparity_step > 0.0 && z > 0.0) {
        const double disparity = focal_baseline / z;
        const double quantised = std::round(disparity / camera.disparity_step) *
                                 camera.disparity_step;
        if (quantised <= 0.0) continue;
        z = focal_baseline / quantised;
      }
      if (z < camera.min_depth || z > camera.max_depth) continue;
      cloud.points.push_back(X_WC * point_C(u, v, z));
      cloud.labels.push_back(on_object ? 1u : 0u);
    }
  }
  cloud.width = static_cast<uint32_t>(cloud.points.size());
  cloud.height = 1;
  if (!with_table) cloud.labels.clear();
  return cloud;
}

}  // namespace engram::grasp_bench
