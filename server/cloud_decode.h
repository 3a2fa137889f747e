// From a request's cloud (api::WireCloud) to a perception::PointCloud.
//
// The api layer decodes JSON points and base64 float32 itself
// (api/float_cloud_codec.h); a "pcd" cloud is parsed here with
// perception::ParsePcd (PCL stays out of api/ and of the C++ client), then
// held to the same rules: finite points, within the point limits. The scene
// service parses its PCD files here too, keeping their NaN points.
// Pure: thread-safe.
#ifndef ENGRAM_SERVER_CLOUD_DECODE_H_
#define ENGRAM_SERVER_CLOUD_DECODE_H_

#include <string>

#include "api/cloud.h"
#include "common/status.h"
#include "perception/point_cloud.h"

namespace engram::server {

/// Parses the PCD file of a "pcd" cloud with perception::ParsePcd, the one
/// place the server reads a request's PCD: non-finite points and the file's
/// organized layout are kept, labels are dropped. `pointer` names the cloud
/// ("/cloud"). ResourceExhausted "<pointer>/data: PCD: ..." for more than
/// limits.max_points; InvalidArgument "<pointer>/data: PCD: ..." for a file
/// that does not parse (a lying header, truncated data, no x/y/z).
StatusOr<perception::PointCloud> ParseWirePcd(const std::string& pcd,
                                              const std::string& pointer,
                                              const api::CloudLimits& limits);

/// `pointer` names the cloud in messages ("/cloud"). Errors as
/// api::DecodeCloud, plus those of ParseWirePcd and of api::CheckCloudPoints
/// for a "pcd" cloud (whose points then lose any organized layout).
StatusOr<perception::PointCloud> ToPointCloud(const api::WireCloud& wire,
                                              const std::string& pointer,
                                              const api::CloudLimits& limits);

/// The inverse, for exports: xyz (+ colours) in `frame`.
api::WireCloud ToWireCloud(const perception::PointCloud& cloud,
                           const std::string& frame);

}  // namespace engram::server

#endif  // ENGRAM_SERVER_CLOUD_DECODE_H_
