// Spin images (Johnson and Hebert 1998) at chosen points of a cloud.
//
// A spin image describes the surface around an oriented point: every
// neighbour is binned by its distance from the normal line (alpha) and its
// signed height along the normal (beta), so it is invariant to any rigid
// motion and to rotation about the normal. The grasp memory uses them as the
// local feature of a grasp's key point (docs/design.md section 6). Computed by
// PCL's SpinImageEstimation (rectangular, point domain, no support-angle
// rejection), so with image width w the image has (w + 1) x (2 w + 1) values
// (9 x 17 = 153 for w = 8), alpha-major, normalised to sum 1.
// Pure functions: thread-safe.
#ifndef ENGRAM_PERCEPTION_SPIN_IMAGE_H_
#define ENGRAM_PERCEPTION_SPIN_IMAGE_H_

#include <Eigen/Core>
#include <vector>

#include "common/status.h"
#include "perception/point_cloud.h"

namespace engram::perception {

struct SpinImageParams {
  /// Bins along alpha (the image has width + 1 rows and 2 width + 1
  /// columns).
  int image_width = 8;
  /// Support radius of the neighbourhood, metres (the paper's 0.09 m).
  double support_length = 0.09;
};

/// Values in one spin image for `params`.
inline int SpinImageSize(const SpinImageParams& params) {
  return (params.image_width + 1) * (2 * params.image_width + 1);
}

/// Spin images at `indices` of `cloud`, with `normals` (one per point of
/// `cloud`, oriented consistently, see normals.h) as the rotation axes and
/// the whole cloud as the support surface. Each image has
/// SpinImageSize(params) values summing to 1, or all zeros when no
/// neighbour falls inside its support. InvalidArgument if sizes disagree, an
/// index is out of range, the normal at a requested index is not finite and
/// unit, the cloud has non-finite points, or params are out of range
/// (image_width must be 8, the one width built in; support_length positive
/// and finite).
StatusOr<std::vector<std::vector<float>>> ComputeSpinImages(
    const PointCloud& cloud, const std::vector<Eigen::Vector3d>& normals,
    const std::vector<int>& indices, const SpinImageParams& params = {});

}  // namespace engram::perception

#endif  // ENGRAM_PERCEPTION_SPIN_IMAGE_H_
