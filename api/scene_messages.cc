#include "api/scene_messages.h"

#include <cmath>
#include <cstring>

#include "api/base64.h"

namespace engram::api {
namespace {

Json Vec(const Vec3& v) { return Json::array({v[0], v[1], v[2]}); }

// Binary float32 points, non-finite ones kept (organized clouds).
Status DecodeBinaryKeepingNaN(const std::string& bytes, bool rgb,
                              const std::string& pointer,
                              const CloudLimits& limits, WireCloud& out) {
  const size_t stride = rgb ? 24 : 12;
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
  out.points.resize(n);
  if (rgb) out.colors.resize(n);
  for (size_t i = 0; i < n; ++i) {
    float f[6] = {0, 0, 0, 0, 0, 0};
    std::memcpy(f, bytes.data() + i * stride, stride);
    out.points[i] = {f[0], f[1], f[2]};
    if (rgb) {
      for (int c = 0; c < 3; ++c) {
        const float v = f[3 + c];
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
                                          const CloudLimits& limits) {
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
  Json plain = v;
  plain.erase("width");
  plain.erase("height");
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
    const Json* data = Find(v, "data");
    if (data == nullptr) return FieldError(data_ptr, "required");
    if (!data->is_string()) {
      return FieldError(data_ptr, "expected a base64 string, got " +
                                      std::string(TypeName(*data)));
    }
    StatusOr<std::string> bytes =
        Base64Decode(data->get_ref<const std::string&>());
    if (!bytes.ok()) return FieldError(data_ptr, bytes.status().message());
    out.cloud.encoding =
        enc == "xyz32" ? CloudEncoding::kXyz32 : CloudEncoding::kXyzRgb32;
    RETURN_IF_ERROR(DecodeBinaryKeepingNaN(
        *bytes, out.cloud.encoding == CloudEncoding::kXyzRgb32, data_ptr,
        limits, out.cloud));
  } else {
    ASSIGN_OR_RETURN(out.cloud, DecodeCloud(plain, pointer, limits));
  }
  if (width) {
    out.width = static_cast<uint32_t>(*width);
    out.height = static_cast<uint32_t>(*height);
    if (out.cloud.encoding != CloudEncoding::kPcd &&
        static_cast<size_t>(*width) * static_cast<size_t>(*height) !=
            out.cloud.points.size()) {
      return FieldError(Child(pointer, "width"),
                        "width * height = " + std::to_string(*width * *height) +
                            " but the " + "cloud has " +
                            std::to_string(out.cloud.points.size()) +
                            " points");
    }
  } else if (out.cloud.encoding != CloudEncoding::kPcd) {
    out.width = static_cast<uint32_t>(out.cloud.points.size());
    out.height = 1;
    for (size_t i = 0; i < out.cloud.points.size(); ++i) {
      const auto& p = out.cloud.points[i];
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) ||
          !std::isfinite(p[2])) {
        return FieldError(Child(pointer, "data"),
                          "point " + std::to_string(i) +
                              " is not finite; only an organized cloud "
                              "(with width and height) may hold NaN points");
      }
    }
  }
  return out;
}

std::string EncodeFloats(const WireCloud& c, bool rgb) {
  const size_t stride = rgb ? 24 : 12;
  std::string bytes(c.points.size() * stride, '\0');
  for (size_t i = 0; i < c.points.size(); ++i) {
    float f[6];
    for (size_t k = 0; k < 3; ++k) f[k] = static_cast<float>(c.points[i][k]);
    for (size_t k = 0; k < 3; ++k) {
      f[3 + k] = i < c.colors.size() ? static_cast<float>(c.colors[i][k]) : 0;
    }
    std::memcpy(bytes.data() + i * stride, f, stride);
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

StatusOr<SceneRequest> ParseSceneRequest(const Json& body,
                                         const CloudLimits& limits) {
  RETURN_IF_ERROR(ExpectObject(
      body, "", {"cloud", "sensor_pose", "table_normal", "include_indices"}));
  SceneRequest r;
  if (const Json* pose = Find(body, "sensor_pose")) {
    ASSIGN_OR_RETURN(WirePose p, ParsePose(*pose, "/sensor_pose"));
    r.sensor_pose = p;
  }
  ASSIGN_OR_RETURN(r.table_normal,
                   ParseOptionalNormal(body, "table_normal", ""));
  ASSIGN_OR_RETURN(std::optional<bool> indices,
                   GetOptionalBool(body, "include_indices", ""));
  r.include_indices = indices.value_or(false);
  const Json* cloud = Find(body, "cloud");
  if (cloud == nullptr) return FieldError("/cloud", "required");
  ASSIGN_OR_RETURN(r.cloud, DecodeSceneCloud(*cloud, limits));
  return r;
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
      {"confidence", o.confidence ? Json(*o.confidence) : Json(nullptr)},
      {"scores", std::move(scores)},
      {"affordance", o.affordance ? Json(*o.affordance) : Json(nullptr)},
      {"first_frame", o.first_frame},
      {"last_frame", o.last_frame},
      {"missed", o.missed}};
  if (o.indices) out["indices"] = *o.indices;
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
  ASSIGN_OR_RETURN(o.confidence, GetOptionalNumber(v, "confidence", pointer));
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
          {"frame", r.frame},
          {"objects", ObjectsJson(r.objects)}};
}

StatusOr<ObjectListResponse> ParseObjectListResponse(const Json& v) {
  ObjectListResponse r;
  ASSIGN_OR_RETURN(r.robot, GetString(v, "robot", ""));
  ASSIGN_OR_RETURN(r.frame, GetInt(v, "frame", "", 0, INT64_MAX));
  ASSIGN_OR_RETURN(r.objects, ParseObjects(v));
  return r;
}

Json ToJson(const std::vector<RobotSummaryWire>& robots) {
  Json list = Json::array();
  for (const RobotSummaryWire& r : robots) {
    list.push_back({{"robot", r.robot},
                    {"frames", r.frames},
                    {"objects", r.objects},
                    {"updated", r.updated}});
  }
  return {{"robots", std::move(list)}};
}

StatusOr<TrackCategoryRequest> ParseTrackCategoryRequest(const Json& body) {
  RETURN_IF_ERROR(ExpectObject(body, "", {"category", "correction"}));
  TrackCategoryRequest r;
  ASSIGN_OR_RETURN(r.category, GetString(body, "category", ""));
  RETURN_IF_ERROR(ValidateName(r.category, "/category"));
  ASSIGN_OR_RETURN(std::optional<bool> c,
                   GetOptionalBool(body, "correction", ""));
  r.correction = c.value_or(false);
  return r;
}

StatusOr<std::string> ParseTrackAffordanceRequest(const Json& body) {
  RETURN_IF_ERROR(ExpectObject(body, "", {"affordance"}));
  ASSIGN_OR_RETURN(std::string a, GetString(body, "affordance", ""));
  RETURN_IF_ERROR(ValidateName(a, "/affordance"));
  if (a == kUnknown) {
    return FieldError("/affordance",
                      "\"Unknown\" is the answer for no match, not a label");
  }
  return a;
}

StatusOr<TrackGraspRequest> ParseTrackGraspRequest(const Json& body) {
  RETURN_IF_ERROR(ExpectObject(body, "", {"pose", "affordance"}));
  TrackGraspRequest r;
  const Json* pose = Find(body, "pose");
  if (pose == nullptr) return FieldError("/pose", "required");
  ASSIGN_OR_RETURN(r.pose, ParsePose(*pose, "/pose"));
  ASSIGN_OR_RETURN(r.affordance, GetString(body, "affordance", ""));
  RETURN_IF_ERROR(ValidateName(r.affordance, "/affordance"));
  return r;
}

StatusOr<TrackPlanRequest> ParseTrackPlanRequest(const Json& body) {
  RETURN_IF_ERROR(ExpectObject(body, "", {"affordance", "workspace"}));
  // The workspace rules are those of /v1/grasps/plan: parse through it with
  // a placeholder cloud, so that both endpoints accept exactly the same.
  Json plan = body;
  plan["cloud"] = {{"points", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}}};
  ASSIGN_OR_RETURN(PlanGraspRequest p, ParsePlanGraspRequest(plan, {}));
  TrackPlanRequest r;
  r.affordance = p.affordance;
  r.workspace = p.workspace;
  return r;
}

StatusOr<int> ParseTrackRecognizeRequest(const Json& body) {
  RETURN_IF_ERROR(ExpectObject(body, "", {"top"}));
  ASSIGN_OR_RETURN(std::optional<int64_t> top,
                   GetOptionalInt(body, "top", "", 1, 100));
  return static_cast<int>(top.value_or(5));
}

}  // namespace engram::api
