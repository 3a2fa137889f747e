// A simulated Kinect-like depth camera: pinhole ray casting plus the sensor's
// noise model.
//
// Each pixel casts one ray through its centre; a hit becomes a depth z
// (along the optical axis), perturbed by Gaussian noise whose standard
// deviation grows with the square of the distance (Khoshelham and Elberink
// 2012: about 1.5 mm at 1 m, 4 cm at 5 m), then quantised the way a
// structured-light sensor quantises disparity (1/8 pixel steps over a
// 7.5 cm baseline), and back-projected through the pixel centre. Surfaces
// seen at grazing angles return nothing, as on the real sensor.
// Camera frame C: x right, y down, z forward (the optical axis), as PCL and
// ROS give Kinect clouds. Pure functions; thread-compatible.
#ifndef ENGRAM_TOOLS_DATAGEN_DEPTH_CAMERA_H_
#define ENGRAM_TOOLS_DATAGEN_DEPTH_CAMERA_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <vector>

#include "common/random.h"
#include "perception/point_cloud.h"
#include "tools/datagen/ray_caster.h"

namespace engram::datagen {

struct DepthCameraParams {
  int width = 640;
  int height = 480;
  /// Focal lengths and principal point, pixels (Kinect v1 depth camera).
  double fx = 525.0;
  double fy = 525.0;
  double cx = 319.5;
  double cy = 239.5;
  /// Returns outside [min_depth, max_depth] metres are dropped.
  double min_depth = 0.4;
  double max_depth = 4.0;
  /// sigma_z = noise_coefficient * z^2 (metres); 0 disables the noise.
  double noise_coefficient = 1.6e-3;
  /// Disparity quantisation: z = focal * baseline / d with d a multiple of
  /// disparity_step pixels (focal = fx). 0 disables it.
  double baseline = 0.075;
  double disparity_step = 0.125;
  /// A hit whose |cos(angle between ray and surface normal)| is below this
  /// returns nothing.
  double min_incidence_cos = 0.08;
};

/// A rectangle of pixels [u0, u1) x [v0, v1).
struct PixelRect {
  int u0 = 0, v0 = 0, u1 = 0, v1 = 0;
};

/// One rendered frame: per pixel, row-major, the measured depth (NaN if no
/// return) and the id of the mesh hit (kNoMesh if none).
struct DepthFrame {
  static constexpr uint32_t kNoMesh = std::numeric_limits<uint32_t>::max();
  int width = 0;
  int height = 0;
  std::vector<float> depth;
  std::vector<uint32_t> mesh_id;
};

/// The camera pose X_WC looking from `eye` at `target`, with the image's
/// "up" as close to `up` as possible. @pre eye != target, up not parallel
/// to the viewing direction.
Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye,
                         const Eigen::Vector3d& target,
                         const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

/// The pixels covering the projection of `box_W` (with `margin` pixels),
/// clipped to the image; empty if the box is behind the camera.
PixelRect ProjectedRect(const Eigen::AlignedBox3d& box_W,
                        const Eigen::Isometry3d& X_WC,
                        const DepthCameraParams& camera, int margin = 2);

/// Renders the scene of `caster` (in frame W) from X_WC. Only pixels inside
/// `roi` are cast (the whole image when roi is empty); the others have no
/// return. Noise draws come from `rng` in row-major pixel order, so the
/// frame is a pure function of its inputs and the rng state.
DepthFrame RenderDepth(const RayCaster& caster, const Eigen::Isometry3d& X_WC,
                       const DepthCameraParams& camera, Rng& rng,
                       const PixelRect& roi = {});

/// Back-projects `frame` into an organized cloud in the camera frame (NaN
/// points where there is no return).
perception::PointCloud ToOrganizedCloud(const DepthFrame& frame,
                                        const DepthCameraParams& camera);

/// The finite points of `frame` whose mesh id is `mesh_id`, unorganized, in
/// the camera frame.
perception::PointCloud PointsOfMesh(const DepthFrame& frame,
                                    const DepthCameraParams& camera,
                                    uint32_t mesh_id);

}  // namespace engram::datagen

#endif  // ENGRAM_TOOLS_DATAGEN_DEPTH_CAMERA_H_
