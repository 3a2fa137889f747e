#include "api/routes.h"

#include <algorithm>

#include "common/check.h"

namespace engram::api {
namespace {

using A = Access;
using R = RouteId;

// docs/api.md lists the endpoints in this order; the server and the docs
// check read this table, never the reverse.
const std::vector<Route>& Table() {
  static const std::vector<Route>* const kRoutes = new std::vector<Route>{
      {R::kHealth, "GET", "/healthz", A::kPublic, "", "json", 200},
      {R::kReady, "GET", "/readyz", A::kPublic, "", "json", 200},
      {R::kMetrics, "GET", "/metrics", A::kAsk, "", "prometheus text", 200},
      {R::kInfo, "GET", "/v1/info", A::kAsk, "", "json", 200},
      {R::kRecognize, "POST", "/v1/recognize", A::kAsk, "RecognizeRequest",
       "RecognizeResponse", 200},
      {R::kListCategories, "GET", "/v1/categories", A::kAsk, "", "CategoryList",
       200},
      {R::kTeachView, "POST", "/v1/categories/{name}/views", A::kTeach,
       "TeachViewRequest", "TeachViewResponse", 201},
      {R::kCategoryViews, "GET", "/v1/categories/{name}/views", A::kAsk, "",
       "json", 200},
      {R::kGetCategory, "GET", "/v1/categories/{name}", A::kAsk, "", "json",
       200},
      {R::kDeleteCategory, "DELETE", "/v1/categories/{name}", A::kAdmin, "",
       "json", 200},
      {R::kTeachAffordance, "POST", "/v1/affordances/{name}/views", A::kTeach,
       "TeachAffordanceRequest", "TeachAffordanceResponse", 201},
      {R::kListAffordances, "GET", "/v1/affordances", A::kAsk, "", "json", 200},
      {R::kPlanGrasp, "POST", "/v1/grasps/plan", A::kPlan, "PlanGraspRequest",
       "PlanGraspResponse", 200},
      {R::kTeachGrasp, "POST", "/v1/grasps", A::kTeach, "TeachGraspRequest",
       "TeachGraspResponse", 201},
      {R::kListGrasps, "GET", "/v1/grasps", A::kAsk, "", "json", 200},
      {R::kExport, "GET", "/v1/export", A::kTransfer, "", "bundle", 200},
      {R::kImport, "POST", "/v1/import", A::kTransfer, "bundle", "json", 200},
      {R::kListTokens, "GET", "/v1/tokens", A::kAdmin, "", "json", 200},
      {R::kCreateToken, "POST", "/v1/tokens", A::kAdmin, "CreateTokenRequest",
       "json", 201},
      {R::kDeleteToken, "DELETE", "/v1/tokens/{name}", A::kAdmin, "", "json",
       200},
      {R::kWhoAmI, "GET", "/v1/whoami", A::kAsk, "", "json", 200},
      {R::kAudit, "GET", "/v1/audit", A::kTransfer, "", "json", 200},
      {R::kConsoleIndex, "GET", "/", A::kPublic, "", "html", 200},
      {R::kConsoleAsset, "GET", "/assets/{file}", A::kPublic, "", "file", 200},
      {R::kPostScene, "POST", "/v1/robots/{robot}/scenes", A::kPlan,
       "SceneRequest", "SceneResponse", 200},
      {R::kListRobots, "GET", "/v1/robots", A::kAsk, "", "RobotSummaryWire[]",
       200},
      {R::kGetRobot, "GET", "/v1/robots/{robot}", A::kAsk, "",
       "RobotSummaryWire", 200},
      {R::kListObjects, "GET", "/v1/robots/{robot}/objects", A::kAsk, "",
       "ObjectListResponse", 200},
      {R::kGetObject, "GET", "/v1/robots/{robot}/objects/{track_id}", A::kAsk,
       "", "SceneObjectWire", 200},
      {R::kLatestScene, "GET", "/v1/robots/{robot}/scene", A::kAsk, "", "json",
       200},
      {R::kTrackCategory, "POST",
       "/v1/robots/{robot}/objects/{track_id}/category", A::kTeach,
       "TrackCategoryRequest", "TeachViewResponse", 201},
      {R::kTrackRecognize, "POST",
       "/v1/robots/{robot}/objects/{track_id}/recognize", A::kAsk,
       "TrackRecognizeRequest", "RecognizeResponse", 200},
      {R::kTrackAffordance, "POST",
       "/v1/robots/{robot}/objects/{track_id}/affordance", A::kTeach,
       "TrackAffordanceRequest", "TeachAffordanceResponse", 201},
      {R::kTrackPlanGrasp, "POST",
       "/v1/robots/{robot}/objects/{track_id}/grasps/plan", A::kPlan,
       "TrackPlanRequest", "PlanGraspResponse", 200},
      {R::kTrackGrasp, "POST", "/v1/robots/{robot}/objects/{track_id}/grasps",
       A::kTeach, "TrackGraspRequest", "TeachGraspResponse", 201},
  };
  return *kRoutes;
}

size_t LiteralCharacters(std::string_view path) {
  size_t n = 0;
  bool in_param = false;
  for (char c : path) {
    if (c == '{') in_param = true;
    if (!in_param) ++n;
    if (c == '}') in_param = false;
  }
  return n;
}

// What one path parameter matches (routes.h).
std::string_view ParameterPattern(std::string_view name) {
  if (name == "track_id") return "([0-9]{1,18})";
  if (name == "file") return "([A-Za-z0-9_.-]{1,128})";
  if (name == "robot") return "([^/]+)";
  return "(.+)";
}

// Appends `path` to `out` with each {param} replaced by `value(param)`.
template <typename Value>
Status ExpandTemplate(std::string_view path, std::string* out, Value value) {
  size_t at = 0;
  while (at < path.size()) {
    const size_t open = path.find('{', at);
    if (open == std::string_view::npos) {
      out->append(path.substr(at));
      break;
    }
    out->append(path.substr(at, open - at));
    const size_t close = path.find('}', open);
    KS_CHECK(close != std::string_view::npos) << "unclosed { in " << path;
    ASSIGN_OR_RETURN(const std::string v,
                     value(path.substr(open + 1, close - open - 1)));
    out->append(v);
    at = close + 1;
  }
  return OkStatus();
}

}  // namespace

const std::vector<Route>& Routes() { return Table(); }

// The rows are in RouteId order, so a reply's row is found by index (checked
// once, on first use).
const Route& RouteFor(RouteId id) {
  static const bool kInOrder = [] {
    for (size_t i = 0; i < Table().size(); ++i) {
      KS_CHECK(static_cast<size_t>(Table()[i].id) == i)
          << "route table row " << i << " (" << Table()[i].path
          << ") is out of RouteId order";
    }
    return true;
  }();
  (void)kInOrder;
  const size_t i = static_cast<size_t>(id);
  KS_CHECK(i < Table().size()) << "no row for route " << i;
  return Table()[i];
}

std::vector<Route> MatchOrder() {
  std::vector<Route> out = Table();
  std::stable_sort(out.begin(), out.end(), [](const Route& a, const Route& b) {
    return LiteralCharacters(a.path) > LiteralCharacters(b.path);
  });
  return out;
}

std::vector<std::string> PathParameters(std::string_view path) {
  std::vector<std::string> out;
  size_t at = 0;
  while ((at = path.find('{', at)) != std::string_view::npos) {
    const size_t end = path.find('}', at);
    KS_CHECK(end != std::string_view::npos) << "unclosed { in " << path;
    out.emplace_back(path.substr(at + 1, end - at - 1));
    at = end + 1;
  }
  return out;
}

std::string PathPattern(const Route& route) {
  std::string out;
  Status s = ExpandTemplate(route.path, &out, [](std::string_view name) {
    return StatusOr<std::string>(std::string(ParameterPattern(name)));
  });
  KS_CHECK(s.ok()) << s.ToString();
  return out;
}

StatusOr<std::string> RoutePath(
    RouteId id, const std::map<std::string, std::string>& params) {
  const std::string_view path = RouteFor(id).path;
  std::string out;
  RETURN_IF_ERROR(ExpandTemplate(
      path, &out, [&](std::string_view name) -> StatusOr<std::string> {
        auto it = params.find(std::string(name));
        if (it == params.end()) {
          return InvalidArgumentError("path parameter '" + std::string(name) +
                                      "' of " + std::string(path) +
                                      ": missing");
        }
        return EncodePathSegment(it->second);
      }));
  return out;
}

std::string EncodePathSegment(std::string_view segment) {
  static const char kHex[] = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : segment) {
    const bool unreserved = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                            (c >= '0' && c <= '9') || c == '-' || c == '_' ||
                            c == '.' || c == '~';
    if (unreserved) {
      out.push_back(static_cast<char>(c));
    } else {
      out.push_back('%');
      out.push_back(kHex[c >> 4]);
      out.push_back(kHex[c & 15]);
    }
  }
  return out;
}

std::string_view AccessName(Access access) {
  switch (access) {
    case Access::kPublic:
      return "public";
    case Access::kAsk:
      return "ask";
    case Access::kPlan:
      return "plan";
    case Access::kTeach:
      return "teach";
    case Access::kTransfer:
      return "transfer";
    case Access::kAdmin:
      return "admin";
  }
  return "?";
}

}  // namespace engram::api
