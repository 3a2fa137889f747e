// Point clouds on the wire: the four encodings a request may use.
//
//   {"frame": "camera", "points": [[x, y, z], ...]}            JSON numbers
//   {"frame": "camera", "points": [[x, y, z, r, g, b], ...]}   with colour
//   {"frame": "camera", "encoding": "xyz32",    "data": "<base64>"}
//   {"frame": "camera", "encoding": "xyzrgb32", "data": "<base64>"}
//   {"frame": "camera", "encoding": "pcd",      "data": "<base64 PCD file>"}
//
// xyz32 is little-endian float32 x, y, z per point (12 bytes); xyzrgb32 adds
// r, g, b as float32 in 0..255 (24 bytes); api/float_cloud_codec.h reads and
// writes those bytes, here and everywhere else. The frame names what the
// coordinates are expressed in; poses in answers come back in the same frame
// ("world" when the request does not say). This layer has no PCL: a "pcd"
// cloud keeps the file's bytes for the server to parse.
// Pure functions: thread-safe.
#ifndef ENGRAM_API_CLOUD_H_
#define ENGRAM_API_CLOUD_H_

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "api/json_fields.h"
#include "common/cloud_limits.h"
#include "common/status.h"

namespace engram::api {

enum class CloudEncoding { kPoints, kXyz32, kXyzRgb32, kPcd };

/// "points", "xyz32", "xyzrgb32", "pcd".
const char* CloudEncodingName(CloudEncoding encoding);

struct WireCloud {
  std::string frame = "world";
  CloudEncoding encoding = CloudEncoding::kPoints;
  /// Metres, finite. Empty for kPcd until the server parses `pcd`.
  std::vector<std::array<double, 3>> points;
  /// Empty, or one colour per point.
  std::vector<std::array<uint8_t, 3>> colors;
  /// The PCD file's bytes (encoding kPcd only).
  std::string pcd;
};

/// The point limits of common/cloud_limits.h.
using CloudLimits = ::engram::CloudLimits;

/// JSON values a request body may hold beside its cloud's points (frame,
/// poses, options; a token's robots).
inline constexpr size_t kJsonValuesBesideClouds = 4096;

/// The most JSON values a body with one cloud may hold (api::ParseJson's
/// `max_values`): a cloud of max_points coloured rows, an array and 6
/// numbers a point, and kJsonValuesBesideClouds. Every request whose cloud
/// is within `limits` fits; a body of more rows is refused (413) as it is
/// parsed, before the DOM of the rows beyond is built.
size_t JsonValueBudget(const CloudLimits& limits);

/// Decodes the cloud object at `pointer`. InvalidArgument, naming the field
/// and why, for: not an object, unknown fields or encoding, points that are
/// not arrays of 3 or 6 finite numbers, colours outside 0..255, rows of mixed
/// width, base64 that does not decode or whose byte count is not a multiple
/// of the point size, non-finite coordinates, fewer than min_points points, a
/// frame that is empty or longer than 256 bytes. ResourceExhausted for more
/// than max_points. A "pcd" payload is only base64-decoded here (its size is
/// checked by the server's parser).
StatusOr<WireCloud> DecodeCloud(const Json& v, const std::string& pointer,
                                const CloudLimits& limits = {});

/// Encodes `cloud` as `encoding` (kPcd: `cloud.pcd` as is).
Json EncodeCloud(const WireCloud& cloud, CloudEncoding encoding);

/// Checks a point set decoded by any means (the server's PCD path) against
/// the same rules: finite, within limits. `pointer` names it in messages.
Status CheckCloudPoints(const std::vector<std::array<double, 3>>& points,
                        const std::string& pointer, const CloudLimits& limits);

}  // namespace engram::api

#endif  // ENGRAM_API_CLOUD_H_
