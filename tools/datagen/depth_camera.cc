#include "tools/datagen/depth_camera.h"

#include <algorithm>
#include <cmath>
#include <optional>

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

std::array<double, 3> ChannelGains(double kelvin, double white_balance) {
  KS_CHECK(kelvin >= 1000 && kelvin <= 40000);
  // Tanner Helland's fit of the sRGB colour of a black body, per channel in
  // [0, 255], from t = kelvin / 100.
  auto black_body = [](double k) -> std::array<double, 3> {
    const double t = k / 100.0;
    const double r =
        t <= 66 ? 255.0 : 329.698727446 * std::pow(t - 60, -0.1332047592);
    const double g = t <= 66 ? 99.4708025861 * std::log(t) - 161.1195681661
                             : 288.1221695283 * std::pow(t - 60, -0.0755148492);
    const double b = t >= 66 ? 255.0
                     : t <= 19
                         ? 0.0
                         : 138.5177312231 * std::log(t - 10) - 305.0447927307;
    return {std::clamp(r, 1.0, 255.0), std::clamp(g, 1.0, 255.0),
            std::clamp(b, 1.0, 255.0)};
  };
  const std::array<double, 3> light = black_body(kelvin);
  const std::array<double, 3> white = black_body(6500.0);
  std::array<double, 3> gain;
  for (size_t k = 0; k < 3; ++k) {
    gain[k] = std::pow(light[k] / white[k], 1.0 - white_balance);
  }
  const double luma = 0.2126 * gain[0] + 0.7152 * gain[1] + 0.0722 * gain[2];
  for (double& g : gain) g /= luma;
  return gain;
}

Illumination DrawIllumination(Rng& rng) {
  Illumination light;
  light.brightness = rng.Uniform(0.7, 1.15);
  light.kelvin = rng.Uniform(2700.0, 7500.0);
  light.gain = ChannelGains(light.kelvin);
  return light;
}

namespace {

// Standard normals from `rng` by Box-Muller, both of each pair used (the
// colour noise needs three per return, so half the draws of Rng::Normal).
class NormalPairs {
 public:
  explicit NormalPairs(Rng& rng) : rng_(rng) {}
  double Next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = rng_.Uniform();
    while (u1 <= 0.0) u1 = rng_.Uniform();
    const double radius = std::sqrt(-2.0 * std::log(u1));
    const double angle = 6.283185307179586 * rng_.Uniform();
    spare_ = radius * std::sin(angle);
    has_spare_ = true;
    return radius * std::cos(angle);
  }

 private:
  Rng& rng_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

// RenderDepth, and RenderRgbd when `light` is given.
DepthFrame Render(const RayCaster& caster, const Eigen::Isometry3d& X_WC,
                  const DepthCameraParams& camera, Rng& rng,
                  const Illumination* light, Rng* colour_rng,
                  const PixelRect& roi) {
  DepthFrame frame;
  frame.width = camera.width;
  frame.height = camera.height;
  const size_t n =
      static_cast<size_t>(camera.width) * static_cast<size_t>(camera.height);
  frame.depth.assign(n, std::numeric_limits<float>::quiet_NaN());
  frame.mesh_id.assign(n, DepthFrame::kNoMesh);
  if (light != nullptr) frame.colors.assign(n, perception::Rgb{0, 0, 0});
  PixelRect r = roi;
  if (r.u1 <= r.u0 || r.v1 <= r.v0) r = {0, 0, camera.width, camera.height};
  const Eigen::Matrix3d R_WC = X_WC.linear();
  const Eigen::Vector3d origin = X_WC.translation();
  const double focal_baseline = camera.fx * camera.baseline;
  std::optional<NormalPairs> colour_noise;
  if (colour_rng != nullptr) colour_noise.emplace(*colour_rng);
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
      if (light == nullptr) continue;
      const double shade =
          light->brightness *
          (light->ambient + (1.0 - light->ambient) * cos_incidence);
      for (size_t k = 0; k < 3; ++k) {
        const double value = hit->colour[k] * shade * light->gain[k] +
                             light->noise_sigma * colour_noise->Next();
        frame.colors[i][k] =
            static_cast<uint8_t>(std::clamp(std::round(value), 0.0, 255.0));
      }
    }
  }
  return frame;
}

}  // namespace

DepthFrame RenderDepth(const RayCaster& caster, const Eigen::Isometry3d& X_WC,
                       const DepthCameraParams& camera, Rng& rng,
                       const PixelRect& roi) {
  return Render(caster, X_WC, camera, rng, nullptr, nullptr, roi);
}

DepthFrame RenderRgbd(const RayCaster& caster, const Eigen::Isometry3d& X_WC,
                      const DepthCameraParams& camera, Rng& rng,
                      const Illumination& light, Rng& colour_rng,
                      const PixelRect& roi) {
  return Render(caster, X_WC, camera, rng, &light, &colour_rng, roi);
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
  cloud.colors = frame.colors;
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
      if (!frame.colors.empty()) cloud.colors.push_back(frame.colors[i]);
    }
  }
  cloud.width = static_cast<uint32_t>(cloud.points.size());
  cloud.height = 1;
  return cloud;
}

}  // namespace engram::datagen
