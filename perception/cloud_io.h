// Reading and writing point cloud files: PCD, PLY and the Washington RGB-D
// Object Dataset's text layout.
//
// PCD goes through PCL's reader (ascii, binary, binary_compressed), except
// the common binary layouts (one value per field: x y z [rgb] [label] float32
// or uint32 and the like), which are read straight from the bytes because
// PCL's reader is slow on 640x480 scenes (docs/performance.md). Either way
// this file checks the header against the bytes first, so a truncated file
// or a header that lies about its size is an error, never a crash or a huge
// allocation.
// Fields x, y, z are required; rgb/rgba and label are read when present.
// Thread-safe (no shared state).
#ifndef ENGRAM_PERCEPTION_CLOUD_IO_H_
#define ENGRAM_PERCEPTION_CLOUD_IO_H_

#include <cstddef>
#include <string>
#include <string_view>

#include "common/status.h"
#include "perception/point_cloud.h"

namespace engram::perception {

struct CloudReadOptions {
  /// Keep non-finite points (organized scenes need them to keep pixel
  /// indices). When false they are dropped and counted.
  bool keep_non_finite = false;
  /// Refuse clouds with more points than this (ResourceExhausted).
  size_t max_points = 10'000'000;
  /// PCD only: refuse a file whose header declares a body (points x bytes a
  /// point, once decompressed) larger than this (ResourceExhausted), before
  /// anything is allocated for it. A binary_compressed body can declare far
  /// more than its size: LZF expands up to 88 times, and a header may lie.
  size_t max_decoded_bytes = size_t{1} << 30;
  /// PCD only: read the body with PCL's reader even for the common binary
  /// layouts that engram reads itself (for comparisons and tests; the
  /// results are the same, PCL's reader is slower).
  bool use_pcl_reader = false;
};

struct CloudReadResult {
  PointCloud cloud;
  /// Non-finite points dropped (0 when keep_non_finite); with it, the number
  /// of non-finite points kept.
  size_t non_finite = 0;
};

/// Reads a point cloud file. The format comes from the extension: .pcd, .ply,
/// .txt (Washington text: lines of `x y z rgb imX imY`, rgb a packed float);
/// otherwise from the content. Errors: NotFound (missing or unreadable file),
/// InvalidArgument (malformed, truncated, no x/y/z), ResourceExhausted (too
/// many points). Each message starts with the path.
StatusOr<CloudReadResult> ReadPointCloudFile(
    const std::string& path, const CloudReadOptions& options = {});

/// Parses the bytes of a PCD file (any of its three encodings).
StatusOr<CloudReadResult> ParsePcd(std::string_view bytes,
                                   const CloudReadOptions& options = {});

/// Parses the Washington dataset's text layout (see ReadPointCloudFile).
StatusOr<CloudReadResult> ParseWashingtonText(
    std::string_view text, const CloudReadOptions& options = {});

enum class PcdEncoding { kAscii, kBinary, kBinaryCompressed };

/// Encodes `cloud` as a PCD file: fields x y z, then rgb (packed float) if
/// it has colours, then label if it has labels; organized layout kept.
StatusOr<std::string> EncodePcd(
    const PointCloud& cloud,
    PcdEncoding encoding = PcdEncoding::kBinaryCompressed);

/// Writes EncodePcd(cloud, encoding) to `path` (replacing it atomically).
Status WritePcdFile(const std::string& path, const PointCloud& cloud,
                    PcdEncoding encoding = PcdEncoding::kBinaryCompressed);

/// Packs a colour as PCL's float `rgb` field does, and back.
float PackRgb(const Rgb& color);
Rgb UnpackRgb(float packed);

}  // namespace engram::perception

#endif  // ENGRAM_PERCEPTION_CLOUD_IO_H_
