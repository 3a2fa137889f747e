#include "api/cloud.h"

#include <algorithm>
#include <cmath>

#include "api/base64.h"
#include "api/float_cloud_codec.h"

namespace engram::api {
namespace {

constexpr size_t kMaxFrameBytes = 256;

Status CheckCount(size_t n, const std::string& pointer,
                  const CloudLimits& limits) {
  if (n > limits.max_points) {
    return ResourceExhaustedError(Where(pointer) + ": " + std::to_string(n) +
                                  " points, more than the limit of " +
                                  std::to_string(limits.max_points));
  }
  if (n < limits.min_points) {
    return FieldError(pointer,
                      std::to_string(n) + (n == 1 ? " point" : " points") +
                          "; at least " + std::to_string(limits.min_points) +
                          " are needed");
  }
  return OkStatus();
}

Status DecodeJsonPoints(const Json& points, const std::string& pointer,
                        const CloudLimits& limits, WireCloud& out) {
  if (!points.is_array()) {
    return FieldError(pointer, "expected an array of [x, y, z] rows, got " +
                                   std::string(TypeName(points)));
  }
  if (points.size() > limits.max_points) {
    return CheckCount(points.size(), pointer, limits);
  }
  out.points.reserve(points.size());
  size_t width = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const Json& row = points[i];
    // Pointers are built only on failure: this loop runs per point.
    if (!row.is_array() || (row.size() != 3 && row.size() != 6)) {
      return FieldError(
          Child(pointer, i),
          row.is_array()
              ? "expected 3 (x, y, z) or 6 (x, y, z, r, g, b) "
                "numbers, got " +
                    std::to_string(row.size())
              : "expected an array, got " + std::string(TypeName(row)));
    }
    if (i == 0) width = row.size();
    if (row.size() != width) {
      return FieldError(Child(pointer, i),
                        "has " + std::to_string(row.size()) +
                            " values but the first row has " +
                            std::to_string(width));
    }
    std::array<double, 3> p{};
    for (size_t k = 0; k < 3; ++k) {
      const Json& v = row[k];
      if (v.is_number_float()) {
        p[k] = v.get_ref<const Json::number_float_t&>();
        if (!std::isfinite(p[k])) {
          return FieldError(Child(Child(pointer, i), k), "not a finite number");
        }
      } else {
        ASSIGN_OR_RETURN(p[k], AsNumber(v, Child(Child(pointer, i), k)));
      }
    }
    out.points.push_back(p);
    if (width == 6) {
      std::array<uint8_t, 3> c{};
      for (size_t k = 0; k < 3; ++k) {
        const std::string where = Child(Child(pointer, i), 3 + k);
        ASSIGN_OR_RETURN(const double v, AsNumber(row[3 + k], where));
        if (v < 0 || v > 255 || v != std::floor(v)) {
          return FieldError(where, "a colour must be an integer in 0..255");
        }
        c[k] = static_cast<uint8_t>(v);
      }
      out.colors.push_back(c);
    }
  }
  return CheckCount(out.points.size(), pointer, limits);
}

Status DecodeBinary(const std::string& bytes, FloatCloudLayout layout,
                    const std::string& pointer, const CloudLimits& limits,
                    WireCloud& out) {
  ASSIGN_OR_RETURN(const size_t n,
                   FloatCloudPointCount(bytes.size(), layout, pointer));
  RETURN_IF_ERROR(CheckCount(n, pointer, limits));
  const bool with_color = layout == FloatCloudLayout::kXyzRgb;
  out.points.resize(n);
  if (with_color) out.colors.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const std::array<float, 3> xyz = ReadFloatXyz(bytes, layout, i);
    for (size_t k = 0; k < 3; ++k) {
      if (!std::isfinite(xyz[k])) {
        return FieldError(pointer,
                          "point " + std::to_string(i) + " is not finite");
      }
      out.points[i][k] = static_cast<double>(xyz[k]);
    }
    if (with_color) {
      const std::array<float, 3> rgb = ReadFloatRgb(bytes, i);
      for (size_t k = 0; k < 3; ++k) {
        const float f = rgb[k];
        if (!(f >= 0.0f && f <= 255.0f)) {
          return FieldError(pointer, "colour of point " + std::to_string(i) +
                                         " is outside 0..255");
        }
        out.colors[i][k] = static_cast<uint8_t>(std::lround(f));
      }
    }
  }
  return OkStatus();
}

}  // namespace

size_t JsonValueBudget(const CloudLimits& limits) {
  constexpr size_t kValuesAPoint = 7;
  const size_t most =
      (kAnyJsonValues - kJsonValuesBesideClouds) / kValuesAPoint;
  return std::min(limits.max_points, most) * kValuesAPoint +
         kJsonValuesBesideClouds;
}

const char* CloudEncodingName(CloudEncoding encoding) {
  switch (encoding) {
    case CloudEncoding::kPoints:
      return "points";
    case CloudEncoding::kXyz32:
      return "xyz32";
    case CloudEncoding::kXyzRgb32:
      return "xyzrgb32";
    case CloudEncoding::kPcd:
      return "pcd";
  }
  return "points";
}

Status CheckCloudPoints(const std::vector<std::array<double, 3>>& points,
                        const std::string& pointer, const CloudLimits& limits) {
  RETURN_IF_ERROR(CheckCount(points.size(), pointer, limits));
  for (size_t i = 0; i < points.size(); ++i) {
    for (double v : points[i]) {
      if (!std::isfinite(v)) {
        return FieldError(pointer,
                          "point " + std::to_string(i) + " is not finite");
      }
    }
  }
  return OkStatus();
}

StatusOr<WireCloud> DecodeCloud(const Json& v, const std::string& pointer,
                                const CloudLimits& limits) {
  RETURN_IF_ERROR(
      ExpectObject(v, pointer, {"frame", "encoding", "points", "data"}));
  WireCloud out;
  ASSIGN_OR_RETURN(std::optional<std::string> frame,
                   GetOptionalString(v, "frame", pointer));
  if (frame) {
    if (frame->empty() || frame->size() > kMaxFrameBytes) {
      return FieldError(Child(pointer, "frame"), "must be 1 to 256 bytes long");
    }
    out.frame = *frame;
  }
  ASSIGN_OR_RETURN(std::optional<std::string> encoding,
                   GetOptionalString(v, "encoding", pointer));
  const std::string enc = encoding.value_or("points");
  const Json* points = Find(v, "points");
  const Json* data = Find(v, "data");
  if (enc == "points") {
    if (data != nullptr) {
      return FieldError(Child(pointer, "data"),
                        "not used with the \"points\" encoding");
    }
    if (points == nullptr) {
      return FieldError(Child(pointer, "points"), "required");
    }
    out.encoding = CloudEncoding::kPoints;
    RETURN_IF_ERROR(
        DecodeJsonPoints(*points, Child(pointer, "points"), limits, out));
    return out;
  }
  if (enc != "xyz32" && enc != "xyzrgb32" && enc != "pcd") {
    return FieldError(Child(pointer, "encoding"),
                      "unknown encoding '" + enc +
                          "'; expected points, xyz32, xyzrgb32 or pcd");
  }
  if (points != nullptr) {
    return FieldError(Child(pointer, "points"),
                      "not used with the \"" + enc + "\" encoding");
  }
  const std::string data_ptr = Child(pointer, "data");
  StatusOr<std::string> bytes = DecodeBase64Field(data, data_ptr);
  if (!bytes.ok()) return bytes.status();
  if (enc == "pcd") {
    out.encoding = CloudEncoding::kPcd;
    out.pcd = *std::move(bytes);
    if (out.pcd.empty()) return FieldError(data_ptr, "empty PCD file");
    return out;
  }
  out.encoding =
      enc == "xyz32" ? CloudEncoding::kXyz32 : CloudEncoding::kXyzRgb32;
  RETURN_IF_ERROR(DecodeBinary(*bytes,
                               out.encoding == CloudEncoding::kXyzRgb32
                                   ? FloatCloudLayout::kXyzRgb
                                   : FloatCloudLayout::kXyz,
                               data_ptr, limits, out));
  return out;
}

Json EncodeCloud(const WireCloud& cloud, CloudEncoding encoding) {
  Json out = {{"frame", cloud.frame}};
  const bool colors =
      cloud.colors.size() == cloud.points.size() && !cloud.colors.empty();
  switch (encoding) {
    case CloudEncoding::kPoints: {
      Json rows = Json::array();
      for (size_t i = 0; i < cloud.points.size(); ++i) {
        const auto& p = cloud.points[i];
        if (colors) {
          const auto& c = cloud.colors[i];
          rows.push_back({p[0], p[1], p[2], c[0], c[1], c[2]});
        } else {
          rows.push_back({p[0], p[1], p[2]});
        }
      }
      out["points"] = std::move(rows);
      return out;
    }
    case CloudEncoding::kXyz32:
    case CloudEncoding::kXyzRgb32: {
      const FloatCloudLayout layout = encoding == CloudEncoding::kXyzRgb32
                                          ? FloatCloudLayout::kXyzRgb
                                          : FloatCloudLayout::kXyz;
      std::string bytes;
      bytes.reserve(cloud.points.size() * FloatPointBytes(layout));
      for (size_t i = 0; i < cloud.points.size(); ++i) {
        const auto& p = cloud.points[i];
        std::array<float, 3> rgb{0.0f, 0.0f, 0.0f};
        if (colors) {
          for (size_t k = 0; k < 3; ++k) {
            rgb[k] = static_cast<float>(cloud.colors[i][k]);
          }
        }
        AppendFloatPoint(bytes, layout,
                         {static_cast<float>(p[0]), static_cast<float>(p[1]),
                          static_cast<float>(p[2])},
                         rgb);
      }
      out["encoding"] = CloudEncodingName(encoding);
      out["data"] = Base64Encode(bytes);
      return out;
    }
    case CloudEncoding::kPcd:
      out["encoding"] = "pcd";
      out["data"] = Base64Encode(cloud.pcd);
      return out;
  }
  return out;
}

}  // namespace engram::api
