// CloudLimits: how many points a cloud engram takes may have, the one rule
// that the wire layer's decoders (api::DecodeCloud, the scene body parser,
// an imported bundle's clouds) enforce and that the server's options
// configure. A plain value.
#ifndef ENGRAM_COMMON_CLOUD_LIMITS_H_
#define ENGRAM_COMMON_CLOUD_LIMITS_H_

#include <cstddef>

namespace engram {

struct CloudLimits {
  /// More points than this is ResourceExhausted.
  size_t max_points = 500'000;
  /// Fewer is InvalidArgument (GOOD needs three distinct points).
  size_t min_points = 3;
  /// A PCD cloud may declare at most this many bytes a point of max_points
  /// (ResourceExhausted beyond, before its body is decoded): x, y, z, rgb,
  /// normals, curvature and padding take 48. It bounds what a small
  /// compressed body can make the server allocate.
  size_t max_pcd_bytes_per_point = 64;
};

}  // namespace engram

#endif  // ENGRAM_COMMON_CLOUD_LIMITS_H_
