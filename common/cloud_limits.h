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
};

}  // namespace engram

#endif  // ENGRAM_COMMON_CLOUD_LIMITS_H_
