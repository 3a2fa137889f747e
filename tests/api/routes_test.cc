// The route table (api/routes.h): path templates become the patterns the
// server matches, the more specific template takes a path two of them
// match whatever the rows' order, the client's paths are built from the
// same rows, and docs/openapi.yaml documents exactly the table's routes.
#include "api/routes.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <set>

#include "tests/testing/paths.h"
#include "tests/testing/status_matchers.h"

namespace engram::api {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

TEST(RoutesTest, EveryRowIsUniqueAndHasItsId) {
  std::set<std::pair<std::string, std::string>> seen;
  for (const Route& r : Routes()) {
    EXPECT_TRUE(seen.emplace(std::string(r.method), std::string(r.path)).second)
        << r.method << " " << r.path << " twice";
    EXPECT_EQ(&RouteFor(r.id), &r) << r.path;
    EXPECT_TRUE(r.status == 200 || r.status == 201) << r.path;
    EXPECT_EQ(r.path.front(), '/') << r.path;
  }
  EXPECT_GE(Routes().size(), 30u);
}

TEST(RoutesTest, TemplatesBecomePatternsWithOneGroupPerParameter) {
  EXPECT_EQ(PathPattern(RouteFor(RouteId::kGetObject)),
            "/v1/robots/([^/]+)/objects/([0-9]{1,18})");
  EXPECT_EQ(PathPattern(RouteFor(RouteId::kTeachView)),
            "/v1/categories/(.+)/views");
  EXPECT_EQ(PathPattern(RouteFor(RouteId::kConsoleAsset)),
            "/assets/([A-Za-z0-9_.-]{1,128})");
  EXPECT_EQ(PathPattern(RouteFor(RouteId::kHealth)), "/healthz");
  EXPECT_THAT(PathParameters("/v1/robots/{robot}/objects/{track_id}/grasps"),
              ElementsAre("robot", "track_id"));
  for (const Route& r : Routes()) {
    const std::regex pattern(PathPattern(r));
    EXPECT_EQ(pattern.mark_count(), PathParameters(r.path).size()) << r.path;
  }
}

// The route a path takes: the first of MatchOrder whose pattern matches, as
// the server registers them.
std::string Taken(std::string_view method, const std::string& path) {
  for (const Route& r : MatchOrder()) {
    if (r.method == method &&
        std::regex_match(path, std::regex(PathPattern(r))))
      return std::string(r.path);
  }
  return "(none)";
}

TEST(RoutesTest, TheMoreSpecificTemplateTakesAPathBothMatch) {
  // {name} admits '/', so "/v1/categories/{name}" matches ".../mug/views"
  // too; the template with more literal characters wins.
  EXPECT_EQ(Taken("GET", "/v1/categories/mug/views"),
            "/v1/categories/{name}/views");
  EXPECT_EQ(Taken("GET", "/v1/categories/mug"), "/v1/categories/{name}");
  EXPECT_EQ(Taken("GET", "/v1/robots/r2"), "/v1/robots/{robot}");
  EXPECT_EQ(Taken("GET", "/v1/robots/r2/objects"),
            "/v1/robots/{robot}/objects");
  EXPECT_EQ(Taken("POST", "/v1/robots/r2/objects/7/grasps/plan"),
            "/v1/robots/{robot}/objects/{track_id}/grasps/plan");
  EXPECT_EQ(Taken("POST", "/v1/robots/r2/objects/7/grasps"),
            "/v1/robots/{robot}/objects/{track_id}/grasps");
  EXPECT_EQ(Taken("POST", "/v1/grasps/plan"), "/v1/grasps/plan");
  // A name with a slash reaches the handler (which answers 400 naming
  // /name) instead of no route.
  EXPECT_EQ(Taken("POST", "/v1/categories/a/b/views"),
            "/v1/categories/{name}/views");
  EXPECT_EQ(Taken("GET", "/v1/teapots"), "(none)");
  EXPECT_EQ(Taken("GET", "/v1/robots/r2/objects/12345678901234567890"),
            "(none)")
      << "a TrackID has at most 18 digits";
  // Every template takes its own example path.
  for (const Route& r : Routes()) {
    std::string example(r.path);
    for (const std::string& p : PathParameters(r.path)) {
      example = std::regex_replace(example, std::regex("\\{" + p + "\\}"),
                                   p == "track_id" ? "42" : "x1");
    }
    EXPECT_EQ(Taken(r.method, example), r.path) << example;
  }
}

std::string PathOf(RouteId id,
                   const std::map<std::string, std::string>& params = {}) {
  StatusOr<std::string> path = RoutePath(id, params);
  return path.ok() ? *path : "error: " + path.status().ToString();
}

TEST(RoutesTest, PathsAreBuiltFromTheTableWithEncodedParameters) {
  EXPECT_EQ(PathOf(RouteId::kTeachView, {{"name", "mug"}}),
            "/v1/categories/mug/views");
  EXPECT_EQ(PathOf(RouteId::kGetObject, {{"robot", "r 2"}, {"track_id", "7"}}),
            "/v1/robots/r%202/objects/7");
  EXPECT_EQ(PathOf(RouteId::kDeleteToken, {{"name", "a/b?c#d"}}),
            "/v1/tokens/a%2Fb%3Fc%23d");
  EXPECT_EQ(PathOf(RouteId::kHealth), "/healthz");
  EXPECT_THAT(
      RoutePath(RouteId::kGetObject, {{"robot", "r2"}}),
      testing::StatusIs(StatusCode::kInvalidArgument, HasSubstr("track_id")));
}

// docs/openapi.yaml's "paths:": each "  /path:" line, then its "    get:"
// (post, delete, ...) lines.
std::set<std::string> DocumentedRoutes() {
  std::ifstream in(::engram::testing::SourceDir() + "/docs/openapi.yaml");
  std::set<std::string> out;
  std::string line;
  std::string path;
  bool in_paths = false;
  const std::regex path_line(R"(^  (/[^:]*):\s*$)");
  const std::regex method_line(R"(^    (get|post|put|patch|delete|options):)");
  std::smatch m;
  while (std::getline(in, line)) {
    if (line == "paths:") {
      in_paths = true;
      continue;
    }
    if (!in_paths) continue;
    if (!line.empty() && line[0] != ' ') break;
    if (std::regex_match(line, m, path_line)) {
      path = m[1];
    } else if (!path.empty() && std::regex_search(line, m, method_line)) {
      std::string method = m[1];
      for (char& c : method) c = static_cast<char>(std::toupper(c));
      out.insert(method + " " + path);
    }
  }
  return out;
}

TEST(RoutesTest, OpenApiDocumentsExactlyTheTable) {
  std::set<std::string> table;
  for (const Route& r : Routes()) {
    table.insert(std::string(r.method) + " " + std::string(r.path));
  }
  const std::set<std::string> documented = DocumentedRoutes();
  ASSERT_GE(documented.size(), 20u) << "docs/openapi.yaml not read";
  for (const std::string& r : table) {
    EXPECT_TRUE(documented.count(r)) << r << " is not in docs/openapi.yaml";
  }
  for (const std::string& r : documented) {
    EXPECT_TRUE(table.count(r)) << r << " is documented but not a route";
  }
}

}  // namespace
}  // namespace engram::api
