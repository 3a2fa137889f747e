#include "api/scene_messages.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string_view>
#include <vector>

#include "api/base64.h"
#include "api/float_cloud_codec.h"

namespace engram::api {
namespace {

Json Vec(const Vec3& v) { return Json::array({v[0], v[1], v[2]}); }

// Strings at least this long are lifted out of a body before nlohmann
// parses it (its lexer copies a string character by character: 13 ms for
// the 4.9 MB of base64 of a 640x480 xyz32 scene, 2 ms for the lift).
constexpr size_t kLiftedString = 4096;
// Marks a lifted string's place; a body that contains it is parsed as is.
constexpr std::string_view kLiftMarker = "engram:lifted-string:";

// A character nlohmann takes as itself inside a string: printable ASCII
// but the quote and the backslash.
constexpr bool IsPlainChar(unsigned char c) {
  return c >= 0x20 && c < 0x7f && c != '"' && c != '\\';
}

// Puts the lifted strings back in their places; false when a string looks
// like a placeholder but is not exactly one of ours, once (a body may spell
// the marker with escapes): the caller then parses the original.
bool PutBack(Json& v, const std::vector<std::string_view>& lifted,
             std::vector<bool>& used) {
  if (v.is_string()) {
    const std::string& s = v.get_ref<const std::string&>();
    if (s.compare(0, kLiftMarker.size(), kLiftMarker) != 0) return true;
    const std::string digits = s.substr(kLiftMarker.size());
    if (digits.empty() || digits.size() > 9 ||
        digits.find_first_not_of("0123456789") != std::string::npos) {
      return false;
    }
    size_t k = 0;
    for (char c : digits) k = 10 * k + static_cast<size_t>(c - '0');
    if (k >= lifted.size() || used[k]) return false;
    used[k] = true;
    v = std::string(lifted[k]);
    return true;
  }
  if (v.is_object() || v.is_array()) {
    for (Json& child : v) {
      if (!PutBack(child, lifted, used)) return false;
    }
  }
  return true;
}

// ParseJson(body, max_values), faster for bodies with long plain strings
// (base64): each is replaced by a short placeholder, the small rest is
// parsed, and the strings are put back. Replacing one well-formed string
// token by another leaves the token structure, hence validity and the
// number of values, unchanged; any other error is reported by parsing the
// original body, so messages and byte offsets are ParseJson's own.
StatusOr<Json> ParseJsonLiftingStrings(std::string_view body,
                                       size_t max_values) {
  if (body.size() < kLiftedString || body.find(kLiftMarker) != body.npos) {
    return ParseJson(body, max_values);
  }
  std::string rest;
  std::vector<std::string_view> lifted;
  size_t copied = 0, i = 0;
  while (i < body.size()) {
    const void* quote = std::memchr(body.data() + i, '"', body.size() - i);
    if (quote == nullptr) break;
    const size_t open =
        static_cast<size_t>(static_cast<const char*>(quote) - body.data());
    size_t j = open + 1;
    bool plain = true;
    while (j < body.size() && body[j] != '"') {
      if (body[j] == '\\') {
        plain = false;
        j += 2;
        continue;
      }
      plain = plain && IsPlainChar(static_cast<unsigned char>(body[j]));
      ++j;
    }
    if (j >= body.size()) break;  // unterminated: ParseJson will say so
    size_t next = j + 1;
    while (next < body.size() && (body[next] == ' ' || body[next] == '\t' ||
                                  body[next] == '\n' || body[next] == '\r')) {
      ++next;
    }
    const bool is_key = next < body.size() && body[next] == ':';
    if (plain && !is_key && j - open - 1 >= kLiftedString) {
      rest.append(body.substr(copied, open - copied));
      rest.append("\"");
      rest.append(kLiftMarker);
      rest.append(std::to_string(lifted.size()));
      rest.append("\"");
      lifted.push_back(body.substr(open + 1, j - open - 1));
      copied = j + 1;
    }
    i = j + 1;
  }
  if (lifted.empty()) return ParseJson(body, max_values);
  rest.append(body.substr(copied));
  StatusOr<Json> json = ParseJson(rest, max_values);
  if (json.status().code() == StatusCode::kResourceExhausted) return json;
  if (!json.ok()) return ParseJson(body, max_values);
  std::vector<bool> used(lifted.size(), false);
  if (!PutBack(*json, lifted, used) ||
      std::find(used.begin(), used.end(), false) != used.end()) {
    return ParseJson(body, max_values);
  }
  return json;
}

// Binary float32 points, non-finite ones kept (organized clouds).
// With keep_floats the checked bytes go to out.floats, not out.cloud.
Status DecodeBinaryKeepingNaN(std::string bytes, bool rgb,
                              const std::string& pointer,
                              const CloudLimits& limits, bool keep_floats,
                              SceneCloudWire& scene) {
  WireCloud& out = scene.cloud;
  const FloatCloudLayout layout =
      rgb ? FloatCloudLayout::kXyzRgb : FloatCloudLayout::kXyz;
  const size_t stride = FloatPointBytes(layout);
  if (bytes.size() % stride != 0) {
    return FieldError(pointer, std::to_string(bytes.size()) +
                                   " bytes is not a multiple of the " +
                                   std::to_string(stride) + "-byte point");
  }
  const size_t n = bytes.size() / stride;
  if (n > limits.max_points) {
    return ResourceExhaustedError(pointer + ": " + std::to_string(n) +
                                  " points exceed the limit of " +
                                  std::to_string(limits.max_points));
  }
  if (n < limits.min_points) {
    return FieldError(pointer, "at least " + std::to_string(limits.min_points) +
                                   " points are needed");
  }
  if (keep_floats) {
    if (rgb) {
      for (size_t i = 0; i < n; ++i) {
        for (float v : ReadFloatRgb(bytes, i)) {
          if (!(v >= 0.0f && v <= 255.0f)) {
            return FieldError(pointer, "point " + std::to_string(i) +
                                           ": colour outside 0..255");
          }
        }
      }
    }
    scene.floats = std::move(bytes);
    scene.floats_rgb = rgb;
    return OkStatus();
  }
  out.points.resize(n);
  if (rgb) out.colors.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const std::array<float, 3> xyz = ReadFloatXyz(bytes, layout, i);
    out.points[i] = {xyz[0], xyz[1], xyz[2]};
    if (rgb) {
      const std::array<float, 3> color = ReadFloatRgb(bytes, i);
      for (int c = 0; c < 3; ++c) {
        const float v = color[static_cast<size_t>(c)];
        if (!(v >= 0.0f && v <= 255.0f)) {
          return FieldError(pointer, "point " + std::to_string(i) +
                                         ": colour outside 0..255");
        }
        out.colors[i][static_cast<size_t>(c)] =
            static_cast<uint8_t>(std::lround(v));
      }
    }
  }
  return OkStatus();
}

StatusOr<SceneCloudWire> DecodeSceneCloud(const Json& v,
                                          const CloudLimits& limits,
                                          bool keep_floats) {
  const std::string pointer = "/cloud";
  RETURN_IF_ERROR(ExpectObject(
      v, pointer, {"frame", "encoding", "points", "data", "width", "height"}));
  SceneCloudWire out;
  ASSIGN_OR_RETURN(std::optional<int64_t> width,
                   GetOptionalInt(v, "width", pointer, 1, 100000));
  ASSIGN_OR_RETURN(std::optional<int64_t> height,
                   GetOptionalInt(v, "height", pointer, 1, 100000));
  if (width.has_value() != height.has_value()) {
    return FieldError(Child(pointer, width ? "height" : "width"),
                      "width and height go together");
  }
  ASSIGN_OR_RETURN(std::optional<std::string> encoding,
                   GetOptionalString(v, "encoding", pointer));
  const std::string enc = encoding.value_or("points");
  if (enc == "xyz32" || enc == "xyzrgb32") {
    // api::DecodeCloud refuses NaN; decode the bytes here, keeping it.
    if (Find(v, "points") != nullptr) {
      return FieldError(Child(pointer, "points"),
                        "not used with the \"" + enc + "\" encoding");
    }
    ASSIGN_OR_RETURN(std::optional<std::string> frame,
                     GetOptionalString(v, "frame", pointer));
    if (frame) {
      if (frame->empty() || frame->size() > 256) {
        return FieldError(Child(pointer, "frame"),
                          "must be 1 to 256 bytes long");
      }
      out.cloud.frame = *frame;
    }
    const std::string data_ptr = Child(pointer, "data");
    ASSIGN_OR_RETURN(std::string bytes,
                     DecodeBase64Field(Find(v, "data"), data_ptr));
    out.cloud.encoding =
        enc == "xyz32" ? CloudEncoding::kXyz32 : CloudEncoding::kXyzRgb32;
    RETURN_IF_ERROR(DecodeBinaryKeepingNaN(
        std::move(bytes), out.cloud.encoding == CloudEncoding::kXyzRgb32,
        data_ptr, limits, keep_floats, out));
  } else {
    Json plain = v;
    plain.erase("width");
    plain.erase("height");
    ASSIGN_OR_RETURN(out.cloud, DecodeCloud(plain, pointer, limits));
  }
  const size_t count = out.point_count();
  if (width) {
    out.width = static_cast<uint32_t>(*width);
    out.height = static_cast<uint32_t>(*height);
    if (out.cloud.encoding != CloudEncoding::kPcd &&
        static_cast<size_t>(*width) * static_cast<size_t>(*height) != count) {
      return FieldError(Child(pointer, "width"),
                        "width * height = " + std::to_string(*width * *height) +
                            " but the " + "cloud has " + std::to_string(count) +
                            " points");
    }
  } else if (out.cloud.encoding != CloudEncoding::kPcd) {
    out.width = static_cast<uint32_t>(count);
    out.height = 1;
    for (size_t i = 0; i < count; ++i) {
      if (!out.PointIsFinite(i)) {
        return FieldError(Child(pointer, "data"),
                          "point " + std::to_string(i) +
                              " is not finite; only an organized cloud "
                              "(with width and height) may hold NaN points");
      }
    }
  }
  return out;
}

}  // namespace

size_t SceneCloudWire::point_count() const {
  if (floats.empty()) return cloud.points.size();
  return floats.size() / FloatPointBytes(floats_rgb ? FloatCloudLayout::kXyzRgb
                                                    : FloatCloudLayout::kXyz);
}

bool SceneCloudWire::PointIsFinite(size_t i) const {
  if (floats.empty()) {
    const auto& p = cloud.points[i];
    return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
  }
  const std::array<float, 3> f = ReadFloatXyz(
      floats, floats_rgb ? FloatCloudLayout::kXyzRgb : FloatCloudLayout::kXyz,
      i);
  return std::isfinite(f[0]) && std::isfinite(f[1]) && std::isfinite(f[2]);
}

namespace {

std::string EncodeFloats(const WireCloud& c, bool rgb) {
  const FloatCloudLayout layout =
      rgb ? FloatCloudLayout::kXyzRgb : FloatCloudLayout::kXyz;
  std::string bytes;
  bytes.reserve(c.points.size() * FloatPointBytes(layout));
  for (size_t i = 0; i < c.points.size(); ++i) {
    std::array<float, 3> xyz{}, color{};
    for (size_t k = 0; k < 3; ++k) xyz[k] = static_cast<float>(c.points[i][k]);
    for (size_t k = 0; k < 3 && i < c.colors.size(); ++k) {
      color[k] = static_cast<float>(c.colors[i][k]);
    }
    AppendFloatPoint(bytes, layout, xyz, color);
  }
  return bytes;
}

StatusOr<std::vector<ScoreWire>> ParseScores(const Json& v,
                                             const std::string& pointer) {
  std::vector<ScoreWire> out;
  const Json* scores = Find(v, "scores");
  if (scores == nullptr || !scores->is_array()) {
    return FieldError(Child(pointer, "scores"), "expected an array");
  }
  for (size_t i = 0; i < scores->size(); ++i) {
    const std::string p = Child(Child(pointer, "scores"), i);
    ScoreWire s;
    ASSIGN_OR_RETURN(s.category, GetString((*scores)[i], "category", p));
    ASSIGN_OR_RETURN(s.posterior, GetNumber((*scores)[i], "posterior", p));
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace

namespace {

StatusOr<SceneRequest> ParseSceneRequestImpl(const Json& body,
                                             const CloudLimits& limits,
                                             bool keep_floats) {
  RETURN_IF_ERROR(ExpectObject(body, "",
                               {"cloud", "sensor_pose", "table_normal",
                                "viewpoint", "include_indices"}));
  SceneRequest r;
  if (const Json* pose = Find(body, "sensor_pose")) {
    ASSIGN_OR_RETURN(WirePose p, ParsePose(*pose, "/sensor_pose"));
    r.sensor_pose = p;
  }
  ASSIGN_OR_RETURN(r.table_normal,
                   ParseOptionalNormal(body, "table_normal", ""));
  ASSIGN_OR_RETURN(r.viewpoint, GetOptionalVector<3>(body, "viewpoint", ""));
  ASSIGN_OR_RETURN(std::optional<bool> indices,
                   GetOptionalBool(body, "include_indices", ""));
  r.include_indices = indices.value_or(false);
  const Json* cloud = Find(body, "cloud");
  if (cloud == nullptr) return FieldError("/cloud", "required");
  ASSIGN_OR_RETURN(r.cloud, DecodeSceneCloud(*cloud, limits, keep_floats));
  return r;
}

}  // namespace

StatusOr<SceneRequest> ParseSceneRequest(const Json& body,
                                         const CloudLimits& limits) {
  return ParseSceneRequestImpl(body, limits, false);
}

StatusOr<SceneRequest> ParseSceneRequestBody(std::string_view body,
                                             const CloudLimits& limits) {
  ASSIGN_OR_RETURN(Json json,
                   ParseJsonLiftingStrings(body, JsonValueBudget(limits)));
  return ParseSceneRequestImpl(json, limits, true);
}

Json ToJson(const SceneRequest& r, CloudEncoding encoding) {
  Json cloud;
  if (encoding == CloudEncoding::kXyz32 ||
      encoding == CloudEncoding::kXyzRgb32) {
    const bool rgb = encoding == CloudEncoding::kXyzRgb32;
    cloud = {{"frame", r.cloud.cloud.frame},
             {"encoding", CloudEncodingName(encoding)},
             {"data", Base64Encode(EncodeFloats(r.cloud.cloud, rgb))}};
  } else {
    cloud = EncodeCloud(r.cloud.cloud, encoding);
  }
  if (r.cloud.height > 1) {
    cloud["width"] = r.cloud.width;
    cloud["height"] = r.cloud.height;
  }
  Json out = {{"cloud", std::move(cloud)}};
  if (r.sensor_pose) out["sensor_pose"] = ToJson(*r.sensor_pose);
  if (r.table_normal) out["table_normal"] = Vec(*r.table_normal);
  if (r.viewpoint) out["viewpoint"] = Vec(*r.viewpoint);
  if (r.include_indices) out["include_indices"] = true;
  return out;
}

Json ToJson(const SceneObjectWire& o) {
  Json scores = Json::array();
  for (const ScoreWire& s : o.scores) {
    scores.push_back({{"category", s.category}, {"posterior", s.posterior}});
  }
  Json out = {
      {"track_id", o.track_id},
      {"box",
       {{"center", Vec(o.box.center)},
        {"dimensions", Vec(o.box.dimensions)},
        {"orientation",
         Json::array({o.box.orientation[0], o.box.orientation[1],
                      o.box.orientation[2], o.box.orientation[3]})}}},
      {"points", o.points},
      {"category", o.category ? Json(*o.category) : Json(nullptr)},
      {"known", o.known ? Json(*o.known) : Json(nullptr)},
      {"nearest", o.nearest ? Json(*o.nearest) : Json(nullptr)},
      {"confidence", o.confidence ? Json(*o.confidence) : Json(nullptr)},
      {"posterior", o.posterior ? Json(*o.posterior) : Json(nullptr)},
      {"scores", std::move(scores)},
      {"affordance", o.affordance ? Json(*o.affordance) : Json(nullptr)},
      {"first_frame", o.first_frame},
      {"last_frame", o.last_frame},
      {"missed", o.missed}};
  if (o.indices) out["indices"] = *o.indices;
  if (o.epoch) out["epoch"] = *o.epoch;
  return out;
}

StatusOr<SceneObjectWire> ParseSceneObject(const Json& v,
                                           const std::string& pointer) {
  if (!v.is_object()) return FieldError(pointer, "expected an object");
  SceneObjectWire o;
  ASSIGN_OR_RETURN(o.track_id, GetInt(v, "track_id", pointer, 1, INT64_MAX));
  const Json* box = Find(v, "box");
  if (box == nullptr) return FieldError(Child(pointer, "box"), "required");
  const std::string bp = Child(pointer, "box");
  ASSIGN_OR_RETURN(o.box.center, GetVector<3>(*box, "center", bp));
  ASSIGN_OR_RETURN(o.box.dimensions, GetVector<3>(*box, "dimensions", bp));
  ASSIGN_OR_RETURN(o.box.orientation, GetVector<4>(*box, "orientation", bp));
  ASSIGN_OR_RETURN(const int64_t points,
                   GetInt(v, "points", pointer, 0, INT64_MAX));
  o.points = static_cast<uint64_t>(points);
  ASSIGN_OR_RETURN(o.category, GetOptionalString(v, "category", pointer));
  ASSIGN_OR_RETURN(o.known, GetOptionalBool(v, "known", pointer));
  ASSIGN_OR_RETURN(o.nearest, GetOptionalString(v, "nearest", pointer));
  ASSIGN_OR_RETURN(o.confidence, GetOptionalNumber(v, "confidence", pointer));
  ASSIGN_OR_RETURN(o.posterior, GetOptionalNumber(v, "posterior", pointer));
  ASSIGN_OR_RETURN(o.scores, ParseScores(v, pointer));
  ASSIGN_OR_RETURN(o.affordance, GetOptionalString(v, "affordance", pointer));
  ASSIGN_OR_RETURN(o.first_frame,
                   GetInt(v, "first_frame", pointer, 0, INT64_MAX));
  ASSIGN_OR_RETURN(o.last_frame,
                   GetInt(v, "last_frame", pointer, 0, INT64_MAX));
  ASSIGN_OR_RETURN(const int64_t missed,
                   GetInt(v, "missed", pointer, 0, 1000000));
  o.missed = static_cast<int>(missed);
  if (const Json* idx = Find(v, "indices")) {
    if (!idx->is_array()) {
      return FieldError(Child(pointer, "indices"), "expected an array");
    }
    std::vector<int64_t> indices;
    indices.reserve(idx->size());
    for (size_t i = 0; i < idx->size(); ++i) {
      if (!(*idx)[i].is_number_integer()) {
        return FieldError(Child(Child(pointer, "indices"), i),
                          "expected an integer");
      }
      indices.push_back((*idx)[i].get<int64_t>());
    }
    o.indices = std::move(indices);
  }
  ASSIGN_OR_RETURN(o.epoch, GetOptionalString(v, "epoch", pointer));
  return o;
}

namespace {
Json ObjectsJson(const std::vector<SceneObjectWire>& objects) {
  Json out = Json::array();
  for (const SceneObjectWire& o : objects) out.push_back(ToJson(o));
  return out;
}

StatusOr<std::vector<SceneObjectWire>> ParseObjects(const Json& v) {
  const Json* objects = Find(v, "objects");
  if (objects == nullptr || !objects->is_array()) {
    return FieldError("/objects", "expected an array");
  }
  std::vector<SceneObjectWire> out;
  for (size_t i = 0; i < objects->size(); ++i) {
    ASSIGN_OR_RETURN(SceneObjectWire o,
                     ParseSceneObject((*objects)[i], Child("/objects", i)));
    out.push_back(std::move(o));
  }
  return out;
}
}  // namespace

Json ToJson(const SceneResponse& r) {
  Json table = nullptr;
  if (r.table) {
    table = {{"normal", Vec(r.table->normal)}, {"point", Vec(r.table->point)}};
  }
  const SceneTimingWire& t = r.timing_ms;
  return {{"robot", r.robot},
          {"epoch", r.epoch},
          {"frame", r.frame},
          {"table", std::move(table)},
          {"objects", ObjectsJson(r.objects)},
          {"timing_ms",
           {{"decode", t.decode},
            {"filter", t.filter},
            {"plane", t.plane},
            {"clusters", t.clusters},
            {"descriptors", t.descriptors},
            {"recognition", t.recognition},
            {"total", t.total}}}};
}

StatusOr<SceneResponse> ParseSceneResponse(const Json& v) {
  SceneResponse r;
  ASSIGN_OR_RETURN(r.robot, GetString(v, "robot", ""));
  ASSIGN_OR_RETURN(std::optional<std::string> epoch,
                   GetOptionalString(v, "epoch", ""));
  r.epoch = epoch.value_or("");
  ASSIGN_OR_RETURN(r.frame, GetInt(v, "frame", "", 0, INT64_MAX));
  if (const Json* table = Find(v, "table")) {
    TableWire t;
    ASSIGN_OR_RETURN(t.normal, GetVector<3>(*table, "normal", "/table"));
    ASSIGN_OR_RETURN(t.point, GetVector<3>(*table, "point", "/table"));
    r.table = t;
  }
  ASSIGN_OR_RETURN(r.objects, ParseObjects(v));
  if (const Json* t = Find(v, "timing_ms")) {
    ASSIGN_OR_RETURN(r.timing_ms.decode, GetNumber(*t, "decode", "/timing_ms"));
    ASSIGN_OR_RETURN(r.timing_ms.filter, GetNumber(*t, "filter", "/timing_ms"));
    ASSIGN_OR_RETURN(r.timing_ms.plane, GetNumber(*t, "plane", "/timing_ms"));
    ASSIGN_OR_RETURN(r.timing_ms.clusters,
                     GetNumber(*t, "clusters", "/timing_ms"));
    ASSIGN_OR_RETURN(r.timing_ms.descriptors,
                     GetNumber(*t, "descriptors", "/timing_ms"));
    ASSIGN_OR_RETURN(r.timing_ms.recognition,
                     GetNumber(*t, "recognition", "/timing_ms"));
    ASSIGN_OR_RETURN(r.timing_ms.total, GetNumber(*t, "total", "/timing_ms"));
  }
  return r;
}

Json ToJson(const ObjectListResponse& r) {
  return {{"robot", r.robot},
          {"epoch", r.epoch},
          {"frame", r.frame},
          {"objects", ObjectsJson(r.objects)}};
}

StatusOr<ObjectListResponse> ParseObjectListResponse(const Json& v) {
  ObjectListResponse r;
  ASSIGN_OR_RETURN(r.robot, GetString(v, "robot", ""));
  ASSIGN_OR_RETURN(std::optional<std::string> epoch,
                   GetOptionalString(v, "epoch", ""));
  r.epoch = epoch.value_or("");
  ASSIGN_OR_RETURN(r.frame, GetInt(v, "frame", "", 0, INT64_MAX));
  ASSIGN_OR_RETURN(r.objects, ParseObjects(v));
  return r;
}

Json ToJson(const RobotSummaryWire& r) {
  return {{"robot", r.robot},
          {"frames", r.frames},
          {"objects", r.objects},
          {"updated", r.updated}};
}

Json ToJson(const std::vector<RobotSummaryWire>& robots) {
  Json list = Json::array();
  for (const RobotSummaryWire& r : robots) list.push_back(ToJson(r));
  return {{"robots", std::move(list)}};
}

StatusOr<RobotSummaryWire> ParseRobotSummary(const Json& body) {
  RETURN_IF_ERROR(
      ExpectObject(body, "", {"robot", "frames", "objects", "updated"}));
  RobotSummaryWire r;
  ASSIGN_OR_RETURN(r.robot, GetString(body, "robot", ""));
  ASSIGN_OR_RETURN(r.frames, GetInt(body, "frames", "", 0,
                                    std::numeric_limits<int64_t>::max()));
  ASSIGN_OR_RETURN(
      const int64_t objects,
      GetInt(body, "objects", "", 0, std::numeric_limits<int64_t>::max()));
  r.objects = static_cast<uint64_t>(objects);
  ASSIGN_OR_RETURN(r.updated, GetString(body, "updated", ""));
  return r;
}

Status ValidateTrackEpoch(std::string_view epoch) {
  if (epoch.empty() || epoch.size() > 64 ||
      epoch.find_first_not_of("0123456789abcdefghijklmnopqrstuvwxyz"
                              "ABCDEFGHIJKLMNOPQRSTUVWXYZ.-") !=
          std::string_view::npos) {
    return FieldError("/epoch",
                      "expected 1 to 64 letters, digits, '.' and '-' (an "
                      "epoch engram answered)");
  }
  return OkStatus();
}

StatusOr<std::optional<std::string>> ParseTrackEpoch(const Json& body) {
  ASSIGN_OR_RETURN(std::optional<std::string> epoch,
                   GetOptionalString(body, "epoch", ""));
  if (epoch) RETURN_IF_ERROR(ValidateTrackEpoch(*epoch));
  return epoch;
}

StatusOr<TrackCategoryRequest> ParseTrackCategoryRequest(const Json& body) {
  RETURN_IF_ERROR(ExpectObject(body, "", {"category", "correction", "epoch"}));
  TrackCategoryRequest r;
  ASSIGN_OR_RETURN(r.category, GetString(body, "category", ""));
  RETURN_IF_ERROR(ValidateName(r.category, "/category"));
  ASSIGN_OR_RETURN(std::optional<bool> c,
                   GetOptionalBool(body, "correction", ""));
  r.correction = c.value_or(false);
  return r;
}

StatusOr<std::string> ParseTrackAffordanceRequest(const Json& body) {
  RETURN_IF_ERROR(ExpectObject(body, "", {"affordance", "epoch"}));
  ASSIGN_OR_RETURN(std::string a, GetString(body, "affordance", ""));
  RETURN_IF_ERROR(ValidateName(a, "/affordance"));
  if (a == kUnknown) {
    return FieldError("/affordance",
                      "\"Unknown\" is the answer for no match, not a label");
  }
  return a;
}

StatusOr<TrackGraspRequest> ParseTrackGraspRequest(const Json& body) {
  RETURN_IF_ERROR(ExpectObject(body, "", {"pose", "affordance", "epoch"}));
  TrackGraspRequest r;
  const Json* pose = Find(body, "pose");
  if (pose == nullptr) return FieldError("/pose", "required");
  ASSIGN_OR_RETURN(r.pose, ParsePose(*pose, "/pose"));
  ASSIGN_OR_RETURN(r.affordance, GetString(body, "affordance", ""));
  RETURN_IF_ERROR(ValidateName(r.affordance, "/affordance"));
  return r;
}

StatusOr<TrackPlanRequest> ParseTrackPlanRequest(const Json& body) {
  RETURN_IF_ERROR(ExpectObject(body, "", {"affordance", "workspace", "epoch"}));
  // The workspace rules are those of /v1/grasps/plan: parse through it with
  // a placeholder cloud, so that both endpoints accept exactly the same.
  Json plan = body;
  plan.erase("epoch");
  plan["cloud"] = {{"points", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}}};
  ASSIGN_OR_RETURN(PlanGraspRequest p, ParsePlanGraspRequest(plan, {}));
  TrackPlanRequest r;
  r.affordance = p.affordance;
  r.workspace = p.workspace;
  return r;
}

StatusOr<int> ParseTrackRecognizeRequest(const Json& body) {
  RETURN_IF_ERROR(ExpectObject(body, "", {"top", "epoch"}));
  ASSIGN_OR_RETURN(std::optional<int64_t> top,
                   GetOptionalInt(body, "top", "", 1, 100));
  return static_cast<int>(top.value_or(5));
}

}  // namespace engram::api
