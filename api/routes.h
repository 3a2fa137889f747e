// The route table: every endpoint of engramd's HTTP API in one place.
//
// Each row is an endpoint: its method, its path template with named
// parameters ("/v1/robots/{robot}/objects/{track_id}"), who may call it,
// and the wire types of its request and answer. The server derives its
// matcher and its metrics labels from the table, the C++ client builds its
// paths from it, and a test holds docs/openapi.yaml to it, so a path is
// spelt once. Adding an endpoint is one row here, one handler in
// server/routes.cc and its wire types (docs/architecture.md).
//
// Path parameters: {name} (a category, affordance or token name) and
// {robot} match one or more characters, {track_id} 1 to 18 digits, {file}
// a console asset's file name. A name may contain any character on the
// wire, so that a bad one is answered 400 naming the field rather than 404;
// where two templates match one path, the one with more literal characters
// wins, whatever the rows' order (MatchOrder).
//
// Pure data and pure functions: thread-safe.
#ifndef ENGRAM_API_ROUTES_H_
#define ENGRAM_API_ROUTES_H_

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.h"

namespace engram::api {

/// Who may call a route: anyone (no token), or a token whose role allows
/// the permission (docs/api.md "Authentication and roles").
enum class Access { kPublic, kAsk, kPlan, kTeach, kTransfer, kAdmin };

/// In the order of the table's rows (api/routes.cc).
enum class RouteId {
  kHealth,
  kReady,
  kMetrics,
  kInfo,
  kRecognize,
  kListCategories,
  kTeachView,
  kCategoryViews,
  kGetCategory,
  kDeleteCategory,
  kTeachAffordance,
  kListAffordances,
  kPlanGrasp,
  kTeachGrasp,
  kListGrasps,
  kExport,
  kImport,
  kListTokens,
  kCreateToken,
  kDeleteToken,
  kWhoAmI,
  kAudit,
  kConsoleIndex,
  kConsoleAsset,
  kPostScene,
  kListRobots,
  kGetRobot,
  kListObjects,
  kGetObject,
  kLatestScene,
  kTrackCategory,
  kTrackRecognize,
  kTrackAffordance,
  kTrackPlanGrasp,
  kTrackGrasp,
};

struct Route {
  RouteId id;
  /// "GET", "POST", "DELETE", ...
  std::string_view method;
  /// The path template; also the route's label in metrics and logs.
  std::string_view path;
  Access access;
  /// The wire types of the body and the answer (api/messages.h,
  /// api/scene_messages.h), "" for none and "json" for a document the
  /// route's docs describe; the success status of the answer.
  std::string_view request;
  std::string_view answer;
  int status;
};

/// Every route, in the order docs/api.md lists them.
const std::vector<Route>& Routes();
/// The row of `id`. @pre id is a RouteId.
const Route& RouteFor(RouteId id);

/// The routes sorted so that a path that two templates match is taken by
/// the more specific one: more literal characters first, then table order.
std::vector<Route> MatchOrder();

/// The ECMAScript regular expression a route's path matches (whole path),
/// one capture group per parameter, in template order.
std::string PathPattern(const Route& route);
/// The parameter names of a template, in order ("robot", "track_id").
std::vector<std::string> PathParameters(std::string_view path);

/// A concrete path for `id`: each {param} replaced by its value from
/// `params`, percent-encoded as one path segment (EncodePathSegment).
/// InvalidArgument naming the parameter when one is missing.
StatusOr<std::string> RoutePath(
    RouteId id, const std::map<std::string, std::string>& params = {});

/// `segment` with every byte outside RFC 3986's unreserved set
/// percent-encoded, so that a name with '/', '?', '#' or spaces stays one
/// path segment.
std::string EncodePathSegment(std::string_view segment);

std::string_view AccessName(Access access);

}  // namespace engram::api

#endif  // ENGRAM_API_ROUTES_H_
