#include "tools/datagen/depth_camera.h"

#include <algorithm>
#include <cmath>

#include "common/check.h"

namespace engram::datagen {

Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye,
                         const Eigen::Vector3d& target,
                         const Eigen::Vector3d& up) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(up);
  KS_CHECK(x.norm() > 1e-9) << "LookAt: up is parallel to the view direction";
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);  // points down in the image
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear().col(0) = x;
  X_WC.linear().col(1) = y;
  X_WC.linear().col(2) = z;
  X_WC.translation() = eye;
  return X_WC;
}

PixelRect ProjectedRect(const Eigen::AlignedBox3d& box_W,
                        const Eigen::Isometry3d& X_WC,
                        const DepthCameraParams& camera, int margin) {
  const Eigen::Isometry3d X_CW = X_WC.inverse();
  double u_lo = 1e30, u_hi = -1e30, v_lo = 1e30, v_hi = -1e30;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d p_C =
        X_CW * box_W.corner(static_cast<Eigen::AlignedBox3d::CornerType>(i));
    if (p_C.z() <= 1e-6) return {};
    const double u = camera.fx * p_C.x() / p_C.z() + camera.cx;
    const double v = camera.fy * p_C.y() / p_C.z() + camera.cy;
    u_lo = std::min(u_lo, u);
    u_hi = std::max(u_hi, u);
    v_lo = std::min(v_lo, v);
    v_hi = std::max(v_hi, v);
  }
  PixelRect r;
  r.u0 =
      std::clamp(static_cast<int>(std::floor(u_lo)) - margin, 0, camera.width);
  r.u1 = std::clamp(static_cast<int>(std::ceil(u_hi)) + margin + 1, 0,
                    camera.width);
  r.v0 =
      std::clamp(static_cast<int>(std::floor(v_lo)) - margin, 0, camera.height);
  r.v1 = std::clamp(static_cast<int>(std::ceil(v_hi)) + margin + 1, 0,
                    camera.height);
  return r;
}

DepthFrame RenderDepth(const RayCaster& caster, const Eigen::Isometry3d& X_WC,
                       const DepthCameraParams& camera, Rng& rng,
                       const PixelRect& roi) {
  DepthFrame frame;
  frame.width = camera.width;
  frame.height = camera.height;
  const size_t n =
      static_cast<size_t>(camera.width) * static_cast<size_t>(camera.height);
  frame.depth.assign(n, std::numeric_limits<float>::quiet_NaN());
  frame.mesh_id.assign(n, DepthFrame::kNoMesh);
  PixelRect r = roi;
  if (r.u1 <= r.u0 || r.v1 <= r.v0) r = {0, 0, camera.width, camera.height};
  const Eigen::Matrix3d R_WC = X_WC.linear();
  const Eigen::Vector3d origin = X_WC.translation();
  const double focal_baseline = camera.fx * camera.baseline;
  for (int v = r.v0; v < r.v1; ++v) {
    for (int u = r.u0; u < r.u1; ++u) {
      // Direction with unit z in the camera frame, so the ray parameter of a
      // hit is its depth.
      const Eigen::Vector3d d_C((u - camera.cx) / camera.fx,
                                (v - camera.cy) / camera.fy, 1.0);
      const Eigen::Vector3d d_W = R_WC * d_C;
      const auto hit = caster.Cast(origin, d_W, 0.0, camera.max_depth * 1.5);
      if (!hit) continue;
      const double cos_incidence = std::abs(hit->normal.dot(d_W)) / d_W.norm();
      if (cos_incidence < camera.min_incidence_cos) continue;
      double z = hit->t;
      if (camera.noise_coefficient > 0) {
        z += camera.noise_coefficient * z * z * rng.Normal();
      }
      if (camera.disparity_step > 0 && z > 0) {
        const double disparity = focal_baseline / z;
        const double quantised = std::round(disparity / camera.disparity_step) *
                                 camera.disparity_step;
        if (quantised <= 0) continue;
        z = focal_baseline / quantised;
      }
      if (z < camera.min_depth || z > camera.max_depth) continue;
      const size_t i =
          static_cast<size_t>(v) * static_cast<size_t>(camera.width) +
          static_cast<size_t>(u);
      frame.depth[i] = static_cast<float>(z);
      frame.mesh_id[i] = hit->mesh_id;
    }
  }
  return frame;
}

namespace {

perception::Point BackProject(const DepthCameraParams& camera, int u, int v,
                              double z) {
  return {(u - camera.cx) / camera.fx * z, (v - camera.cy) / camera.fy * z, z};
}

}  // namespace

perception::PointCloud ToOrganizedCloud(const DepthFrame& frame,
                                        const DepthCameraParams& camera) {
  perception::PointCloud cloud;
  cloud.width = static_cast<uint32_t>(frame.width);
  cloud.height = static_cast<uint32_t>(frame.height);
  cloud.points.reserve(frame.depth.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int v = 0; v < frame.height; ++v) {
    for (int u = 0; u < frame.width; ++u) {
      const float z = frame.depth[static_cast<size_t>(v * frame.width + u)];
      cloud.points.push_back(std::isfinite(z)
                                 ? BackProject(camera, u, v, z)
                                 : perception::Point(nan, nan, nan));
    }
  }
  return cloud;
}

perception::PointCloud PointsOfMesh(const DepthFrame& frame,
                                    const DepthCameraParams& camera,
                                    uint32_t mesh_id) {
  perception::PointCloud cloud;
  for (int v = 0; v < frame.height; ++v) {
    for (int u = 0; u < frame.width; ++u) {
      const size_t i = static_cast<size_t>(v * frame.width + u);
      if (frame.mesh_id[i] != mesh_id || !std::isfinite(frame.depth[i])) {
        continue;
      }
      cloud.points.push_back(BackProject(camera, u, v, frame.depth[i]));
    }
  }
  cloud.width = static_cast<uint32_t>(cloud.points.size());
  cloud.height = 1;
  return cloud;
}

}  // namespace engram::datagen
