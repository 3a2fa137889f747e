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
// With colour (RenderRgbd), each return also gets the colour the registered
// RGB camera would see: the surface colour times Lambertian shading under a
// light at the camera, times the view's illumination (brightness and colour
// temperature), plus per-pixel Gaussian sensor noise.
// Camera frame C: x right, y down, z forward (the optical axis), as PCL and
// ROS give Kinect clouds. Pure functions; thread-compatible.
#ifndef ENGRAM_TOOLS_DATAGEN_DEPTH_CAMERA_H_
#define ENGRAM_TOOLS_DATAGEN_DEPTH_CAMERA_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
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

/// The light of one view and the colour sensor's noise. A surface of colour
/// a seen at incidence cosine c measures, per channel k,
///   a_k * brightness * gain_k * (ambient + (1 - ambient) * c) + N(0, sigma^2)
/// rounded and clamped to [0, 255].
struct Illumination {
  /// Overall exposure: 1 = a surface facing the camera shows its colour.
  double brightness = 1.0;
  /// Colour temperature of the light, kelvin (ground truth), and the
  /// per-channel gain it leaves after the camera's white balance.
  double kelvin = 6500.0;
  std::array<double, 3> gain = {1.0, 1.0, 1.0};
  /// Fraction of the light that does not depend on the surface's angle.
  double ambient = 0.3;
  /// Standard deviation of the per-channel sensor noise, units of 255.
  double noise_sigma = 3.0;
};

/// Draws the illumination of one view from `rng`: brightness uniform in
/// [0.7, 1.15], colour temperature uniform in [2700, 7500] K (warm indoor
/// bulbs to overcast daylight), of whose cast the white balance leaves half
/// (ChannelGains).
Illumination DrawIllumination(Rng& rng);

/// Per-channel gains of light of colour temperature `kelvin` relative to
/// 6500 K (Tanner Helland's fit of the black-body colours), of which the
/// camera's white balance removes `white_balance` (0: none, 1: all, in log
/// space), scaled to unit luma (Rec. 709). @pre 1000 <= kelvin <= 40000.
std::array<double, 3> ChannelGains(double kelvin, double white_balance = 0.5);

/// A rectangle of pixels [u0, u1) x [v0, v1).
struct PixelRect {
  int u0 = 0, v0 = 0, u1 = 0, v1 = 0;
};

/// One rendered frame: per pixel, row-major, the measured depth (NaN if no
/// return), the id of the mesh hit (kNoMesh if none) and, when rendered
/// with colour, the measured colour (black where there is no return).
struct DepthFrame {
  static constexpr uint32_t kNoMesh = std::numeric_limits<uint32_t>::max();
  int width = 0;
  int height = 0;
  std::vector<float> depth;
  std::vector<uint32_t> mesh_id;
  /// Empty, or one colour per pixel (as PointCloud::colors).
  std::vector<perception::Rgb> colors;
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

/// As RenderDepth, with the same depths for the same `rng` state, and also
/// the colour of every pixel with a return under `light` (Illumination).
/// The colour noise is drawn from `colour_rng` (three normals per return, in
/// row-major order, Box-Muller pairs), never from `rng`, so colour does not
/// move a point.
DepthFrame RenderRgbd(const RayCaster& caster, const Eigen::Isometry3d& X_WC,
                      const DepthCameraParams& camera, Rng& rng,
                      const Illumination& light, Rng& colour_rng,
                      const PixelRect& roi = {});

/// Back-projects `frame` into an organized cloud in the camera frame (NaN
/// points where there is no return), with the frame's colours if it has
/// them.
perception::PointCloud ToOrganizedCloud(const DepthFrame& frame,
                                        const DepthCameraParams& camera);

/// The finite points of `frame` whose mesh id is `mesh_id`, unorganized, in
/// the camera frame, with their colours if the frame has them.
perception::PointCloud PointsOfMesh(const DepthFrame& frame,
                                    const DepthCameraParams& camera,
                                    uint32_t mesh_id);

}  // namespace engram::datagen

#endif  // ENGRAM_TOOLS_DATAGEN_DEPTH_CAMERA_H_
