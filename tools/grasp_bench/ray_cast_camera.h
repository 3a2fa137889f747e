// The ray-cast depth camera's sensor model: from the exact depth and the
// surface hit of one ray per pixel to the points a structured-light sensor
// would return.
//
// The simulator casts the rays against its MuJoCo geometry (mj_ray); this
// unit applies the data generator's sensor model (datagen's
// DepthCameraParams: depth noise growing with z^2, disparity quantisation,
// no return at grazing incidence) to those hits. mj_ray gives no surface
// normal, so incidence is judged from the neighbouring pixels on the same
// surface. Kept apart from the simulator so that it can be tested on
// synthetic hits without MuJoCo.
//
// Pure functions (the noise comes from the caller's Rng): thread-safe for
// distinct Rngs.
#ifndef ENGRAM_TOOLS_GRASP_BENCH_RAY_CAST_CAMERA_H_
#define ENGRAM_TOOLS_GRASP_BENCH_RAY_CAST_CAMERA_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "common/random.h"
#include "common/status.h"
#include "perception/point_cloud.h"
#include "tools/datagen/depth_camera.h"

namespace engram::grasp_bench {

/// OK, or InvalidArgument naming what is wrong: the image size (1..8192),
/// the intrinsics (finite, fx, fy > 0), the depth range, the noise
/// parameters (finite, >= 0), or X_WC not being a rigid transform.
Status ValidateRayCastCamera(const datagen::DepthCameraParams& camera,
                             const Eigen::Isometry3d& X_WC);

/// The ray through pixel (u, v) in the camera frame C, scaled to unit z: a
/// hit at distance t along it lies at depth t.
inline Eigen::Vector3d CameraRay(const datagen::DepthCameraParams& camera,
                                 int u, int v) {
  return Eigen::Vector3d((u - camera.cx) / camera.fx,
                         (v - camera.cy) / camera.fy, 1.0);
}

/// One ray per pixel of `rect`, row-major (index (v - v0) * width + u - u0).
struct RayHits {
  datagen::PixelRect rect;
  /// Exact depth along CameraRay, metres; negative where the ray hit nothing.
  std::vector<double> depth;
  /// Id of the surface hit (neighbours with the same id judge incidence).
  std::vector<int> surface;
  /// Nonzero where the surface hit belongs to the object.
  std::vector<unsigned char> on_object;
};

/// The points the sensor returns for `hits`, in W (X_WC places the camera),
/// pixels in row-major order (the data generator's order of noise draws).
/// Only object points unless `with_table`; then every hit is returned and
/// labelled 1 on the object, 0 elsewhere (labels are empty otherwise).
/// @pre camera and X_WC pass ValidateRayCastCamera; the three vectors of
/// `hits` have one entry per pixel of its rect.
perception::PointCloud SenseRayHits(const datagen::DepthCameraParams& camera,
                                    const Eigen::Isometry3d& X_WC,
                                    const RayHits& hits, Rng& rng,
                                    bool with_table);

}  // namespace engram::grasp_bench

#endif  // ENGRAM_TOOLS_GRASP_BENCH_RAY_CAST_CAMERA_H_
