// The bad-input catalogue: malformed requests of every kind against the real
// engramd. Each must get the expected HTTP status and error code (and a
// message naming the field), and none may change anything stored: the
// export and the audit log are the same before and after.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>
#include <cstring>

#include "api/base64.h"
#include "clients/cpp/engram_client.h"
#include "perception/cloud_io.h"
#include "tests/server/engramd_testing.h"
#include "tests/testing/status_matchers.h"

namespace engram::testing {
namespace {

using api::Json;

struct Case {
  std::string name;
  std::string method;
  std::string path;
  std::string body;
  int status;
  std::string code;
  /// Part of the message (the field), "" to skip.
  std::string message;
  std::string token = kTeacherToken;
  std::string content_type = "application/json";
};

std::string Points(int n, uint64_t seed = 3) {
  const perception::PointCloud v = SyntheticView("box", seed, 400);
  Json rows = Json::array();
  for (int i = 0; i < n; ++i) {
    const auto& p = v.points[static_cast<size_t>(i) % v.size()];
    rows.push_back({p.x(), p.y(), p.z()});
  }
  return rows.dump();
}

std::string Cloud(int n) { return "{\"points\":" + Points(n) + "}"; }

std::string Xyz32(const std::vector<float>& values) {
  std::string bytes(values.size() * 4, '\0');
  std::memcpy(bytes.data(), values.data(), bytes.size());
  return api::Base64Encode(bytes);
}

std::vector<float> FloatPoints(int n) {
  const perception::PointCloud v = SyntheticView("can", 4, 400);
  std::vector<float> out;
  for (int i = 0; i < n; ++i) {
    const auto& p = v.points[static_cast<size_t>(i) % v.size()];
    out.push_back(static_cast<float>(p.x()));
    out.push_back(static_cast<float>(p.y()));
    out.push_back(static_cast<float>(p.z()));
  }
  return out;
}

std::string LyingPcd() {
  StatusOr<std::string> pcd = perception::EncodePcd(
      SyntheticView("mug", 5, 200), perception::PcdEncoding::kBinary);
  KS_CHECK(pcd.ok());
  std::string text = *pcd;
  // Claim ten times the points the data holds.
  const size_t at = text.find("POINTS ");
  const size_t end = text.find('\n', at);
  const int n = std::stoi(text.substr(at + 7, end - at - 7));
  text.replace(at, end - at, "POINTS " + std::to_string(10 * n));
  const size_t w = text.find("WIDTH ");
  const size_t wend = text.find('\n', w);
  text.replace(w, wend - w, "WIDTH " + std::to_string(10 * n));
  return text;
}

std::string GraspBody(const std::string& pose,
                      const std::string& affordance = "\"side_grasp\"") {
  return "{\"cloud\":" + Cloud(400) + ",\"affordance\":" + affordance +
         ",\"pose\":" + pose + "}";
}

constexpr const char* kGoodPose =
    "{\"position\":[0.12,-0.01,0.065],\"orientation\":[0,0,0,1]}";

std::vector<Case> Catalogue() {
  const std::string teach = "/v1/categories/box/views";
  const std::string ask = "/v1/recognize";
  std::vector<Case> c = {
      {"invalid JSON", "POST", teach, "{\"cloud\":", 400, "INVALID_ARGUMENT",
       "invalid JSON"},
      {"JSON with NaN", "POST", teach,
       "{\"cloud\":{\"points\":[[NaN,0,0],[1,0,0],[0,1,0]]}}", 400,
       "INVALID_ARGUMENT", "invalid JSON"},
      {"body not an object", "POST", teach, "[1,2,3]", 400, "INVALID_ARGUMENT",
       "expected an object"},
      {"missing cloud", "POST", teach, "{}", 400, "INVALID_ARGUMENT",
       "/cloud: required"},
      {"cloud of wrong type", "POST", teach, "{\"cloud\":5}", 400,
       "INVALID_ARGUMENT", "/cloud: expected an object"},
      {"points of wrong type", "POST", teach,
       "{\"cloud\":{\"points\":\"many\"}}", 400, "INVALID_ARGUMENT",
       "/cloud/points"},
      {"row of two numbers", "POST", teach,
       "{\"cloud\":{\"points\":[[0,0,0],[1,2],[0,1,0]]}}", 400,
       "INVALID_ARGUMENT", "/cloud/points/1"},
      {"coordinate as string", "POST", teach,
       "{\"cloud\":{\"points\":[[0,0,0],[1,0,0],[0,1,0],[0,\"1\",0]]}}", 400,
       "INVALID_ARGUMENT", "/cloud/points/3/1: expected a number"},
      {"infinite coordinate", "POST", teach,
       "{\"cloud\":{\"points\":[[0,0,0],[1,0,0],[1e999,1,0]]}}", 400,
       "INVALID_ARGUMENT", "number overflow parsing '1e999'"},
      {"infinite coordinate in xyz32", "POST", teach,
       "{\"cloud\":{\"encoding\":\"xyz32\",\"data\":\"" +
           Xyz32({0, 0, 0, 1, 0, 0, INFINITY, 1, 0}) + "\"}}",
       400, "INVALID_ARGUMENT", "/cloud/data: point 2 is not finite"},
      {"NaN in xyz32", "POST", teach,
       "{\"cloud\":{\"encoding\":\"xyz32\",\"data\":\"" +
           Xyz32({0, 0, 0, 1, 0, 0, 0, 1, 0, 0, std::nanf(""), 1}) + "\"}}",
       400, "INVALID_ARGUMENT", "/cloud/data: point 3 is not finite"},
      {"empty cloud", "POST", teach, "{\"cloud\":{\"points\":[]}}", 400,
       "INVALID_ARGUMENT", "/cloud/points: 0 points"},
      {"one point", "POST", teach, "{\"cloud\":{\"points\":[[0,0,0]]}}", 400,
       "INVALID_ARGUMENT", "1 point;"},
      {"all points identical", "POST", teach,
       "{\"cloud\":{\"points\":[[0,0,0],[0,0,0],[0,0,0],[0,0,0]]}}", 400,
       "INVALID_ARGUMENT", "/cloud"},
      {"too many points", "POST", teach,
       "{\"cloud\":{\"encoding\":\"xyz32\",\"data\":\"" +
           Xyz32(FloatPoints(5001)) + "\"}}",
       413, "RESOURCE_EXHAUSTED", "5001 points"},
      {"oversized body", "POST", teach,
       "{\"cloud\":{\"points\":" + Points(9000) + "}}", 413,
       "RESOURCE_EXHAUSTED", "body"},
      {"truncated base64", "POST", teach,
       "{\"cloud\":{\"encoding\":\"xyz32\",\"data\":\"" +
           Xyz32(FloatPoints(10)).substr(0, 37) + "\"}}",
       400, "INVALID_ARGUMENT", "/cloud/data: base64 length"},
      {"base64 with a bad character", "POST", teach,
       "{\"cloud\":{\"encoding\":\"xyz32\",\"data\":\"AAAA*AAA\"}}", 400,
       "INVALID_ARGUMENT", "/cloud/data: base64: invalid character"},
      {"xyz32 not whole points", "POST", teach,
       "{\"cloud\":{\"encoding\":\"xyz32\",\"data\":\"" +
           api::Base64Encode(std::string(40, '\0')) + "\"}}",
       400, "INVALID_ARGUMENT", "12-byte points"},
      {"PCD with a lying header", "POST", teach,
       "{\"cloud\":{\"encoding\":\"pcd\",\"data\":\"" +
           api::Base64Encode(LyingPcd()) + "\"}}",
       400, "INVALID_ARGUMENT", "/cloud/data: PCD"},
      {"PCD that is not one", "POST", teach,
       "{\"cloud\":{\"encoding\":\"pcd\",\"data\":\"" +
           api::Base64Encode("hello, not a point cloud") + "\"}}",
       400, "INVALID_ARGUMENT", "/cloud/data: PCD"},
      {"unknown encoding", "POST", teach,
       "{\"cloud\":{\"encoding\":\"xyz64\",\"data\":\"AAAA\"}}", 400,
       "INVALID_ARGUMENT", "/cloud/encoding: unknown encoding 'xyz64'"},
      {"unknown field", "POST", teach,
       "{\"cloud\":" + Cloud(50) + ",\"corection\":true}", 400,
       "INVALID_ARGUMENT", "/corection: unknown field"},
      {"correction of wrong type", "POST", teach,
       "{\"cloud\":" + Cloud(50) + ",\"correction\":\"yes\"}", 400,
       "INVALID_ARGUMENT", "/correction: expected true or false"},
      {"colour out of range", "POST", teach,
       "{\"cloud\":{\"points\":[[0,0,0,300,0,0],[1,0,0,1,1,1],[0,1,0,1,1,1]]}"
       "}",
       400, "INVALID_ARGUMENT", "/cloud/points/0/3"},
      {"empty frame", "POST", teach,
       "{\"cloud\":{\"frame\":\"\",\"points\":" + Points(50) + "}}", 400,
       "INVALID_ARGUMENT", "/cloud/frame"},
      {"name with a quote", "POST", "/v1/categories/mu%22g/views",
       "{\"cloud\":" + Cloud(50) + "}", 400, "INVALID_ARGUMENT",
       "/name: character 2 is '\"'"},
      {"name with a slash", "POST", "/v1/categories/a%2Fb/views",
       "{\"cloud\":" + Cloud(50) + "}", 400, "INVALID_ARGUMENT", "/name"},
      {"name with an SQL fragment", "POST",
       "/v1/categories/x%27%3B%20DROP%20TABLE%20views%3B--/views",
       "{\"cloud\":" + Cloud(50) + "}", 400, "INVALID_ARGUMENT", "/name"},
      {"non-ASCII name", "POST", "/v1/categories/tasse%C3%A0/views",
       "{\"cloud\":" + Cloud(50) + "}", 400, "INVALID_ARGUMENT", "non-ASCII"},
      {"name too long", "POST",
       "/v1/categories/" + std::string(65, 'a') + "/views",
       "{\"cloud\":" + Cloud(50) + "}", 400, "INVALID_ARGUMENT", "at most 64"},
      {"wrong content type", "POST", teach, "{\"cloud\":" + Cloud(50) + "}",
       400, "INVALID_ARGUMENT", "Content-Type", kTeacherToken, "text/plain"},
      {"missing token", "POST", teach, "{\"cloud\":" + Cloud(50) + "}", 401,
       "UNAUTHENTICATED", "missing Authorization", ""},
      {"unknown token", "POST", ask, "{\"cloud\":" + Cloud(50) + "}", 401,
       "UNAUTHENTICATED", "unknown token", "not-a-real-token-123456"},
      {"reader token teaching", "POST", teach, "{\"cloud\":" + Cloud(50) + "}",
       403, "PERMISSION_DENIED", "role reader", kReaderToken},
      {"robot token teaching (not allowed here)", "POST", teach,
       "{\"cloud\":" + Cloud(50) + "}", 403, "PERMISSION_DENIED", "role robot",
       kRobotToken},
      {"teacher deleting", "DELETE", "/v1/categories/box", "", 403,
       "PERMISSION_DENIED", "role teacher"},
      {"unknown category on delete", "DELETE", "/v1/categories/teapot", "", 404,
       "NOT_FOUND", "teapot", kAdminToken},
      {"unknown category on get", "GET", "/v1/categories/teapot", "", 404,
       "NOT_FOUND", "teapot", kReaderToken},
      {"unknown route", "GET", "/v1/teapots", "", 404, "NOT_FOUND", "no route"},
      {"grasp with a non-unit quaternion", "POST", "/v1/grasps",
       GraspBody("{\"position\":[0,0,0],\"orientation\":[0,0,0,2]}"), 400,
       "INVALID_ARGUMENT", "/pose/orientation: not a unit quaternion"},
      {"grasp without a pose", "POST", "/v1/grasps",
       "{\"cloud\":" + Cloud(400) + ",\"affordance\":\"side_grasp\"}", 400,
       "INVALID_ARGUMENT", "/pose: required"},
      {"grasp for Unknown", "POST", "/v1/grasps",
       GraspBody(kGoodPose, "\"Unknown\""), 400, "INVALID_ARGUMENT",
       "/affordance"},
      {"grasp pose pointing away from the object", "POST", "/v1/grasps",
       GraspBody("{\"position\":[3,3,3],\"orientation\":[0,0,0,1]}"), 400,
       "FAILED_PRECONDITION", "/pose"},
      {"zero table normal", "POST", ask,
       "{\"cloud\":" + Cloud(50) + ",\"table_normal\":[0,0,0]}", 400,
       "INVALID_ARGUMENT", "/table_normal", kReaderToken},
      {"top out of range", "POST", ask,
       "{\"cloud\":" + Cloud(50) + ",\"top\":0}", 400, "INVALID_ARGUMENT",
       "/top", kReaderToken},
      {"workspace box inside out", "POST", "/v1/grasps/plan",
       "{\"cloud\":" + Cloud(50) +
           ",\"workspace\":{\"box\":{\"min\":[1,1,1],\"max\":[0,0,0]}}}",
       400, "INVALID_ARGUMENT", "/workspace/box/min", kRobotToken},
      {"affordance named Unknown", "POST", "/v1/affordances/Unknown/views",
       "{\"cloud\":" + Cloud(50) + "}", 400, "INVALID_ARGUMENT", "/name"},
      {"import of a foreign bundle", "POST", "/v1/import",
       "{\"format\":\"other\",\"version\":1}", 400, "INVALID_ARGUMENT",
       "/format"},
      {"import with a bad view deep inside", "POST", "/v1/import",
       "{\"format\":\"engram-knowledge\",\"version\":1,\"views\":[{"
       "\"category\":\"box\",\"cloud\":" +
           Cloud(50) +
           "},{\"category\":\"box\",\"cloud\":{\"points\":[[0,0,0]]}}]}",
       400, "INVALID_ARGUMENT", "/views/1/cloud/points"},
      {"nesting too deep", "POST", ask,
       std::string(40, '[') + std::string(40, ']'), 400, "INVALID_ARGUMENT",
       "nesting deeper", kReaderToken},
      {"token with a bad role", "POST", "/v1/tokens",
       "{\"name\":\"x\",\"role\":\"root\"}", 400, "INVALID_ARGUMENT", "/role",
       kAdminToken},
  };
  return c;
}

int64_t AuditRows(const std::string& db) {
  sqlite3* h = nullptr;
  sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr);
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(h, "SELECT count(*) FROM audit_log", -1, &st, nullptr);
  int64_t n = -1;
  if (sqlite3_step(st) == SQLITE_ROW) n = sqlite3_column_int64(st, 0);
  sqlite3_finalize(st);
  sqlite3_close(h);
  return n;
}

TEST(BadInputTest, EveryCaseGetsItsErrorAndChangesNothing) {
  TempDir dir;
  const std::string db = dir.File("engram.db");
  const std::string tokens = WriteTokensFile(dir);
  StatusOr<std::unique_ptr<EngramdProcess>> server =
      EngramdProcess::Start(db, dir.path(),
                            {"--tokens", tokens, "--max-body-bytes", "262144",
                             "--max-points", "5000"});
  ASSERT_OK(server);
  client::Client teacher = ClientOn((*server)->port(), kTeacherToken);
  // Some knowledge first, so that "unchanged" means something.
  api::TeachViewRequest t;
  t.cloud = ToWire(SyntheticView("box", 1, 400));
  ASSERT_OK(teacher.TeachView("box", t));
  api::TeachAffordanceRequest a;
  a.cloud = ToWire(SyntheticView("box", 2, 400));
  ASSERT_OK(teacher.TeachAffordance("side_grasp", a));

  auto snapshot = [&] {
    StatusOr<Json> e = teacher.Export();
    KS_CHECK(e.ok()) << e.status().ToString();
    e->erase("exported_at");
    return e->dump();
  };
  const std::string before = snapshot();
  const int64_t audit_before = AuditRows(db);

  const std::vector<Case> cases = Catalogue();
  ASSERT_GE(cases.size(), 30u);
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    StatusOr<client::RawResponse> res =
        teacher.Send(c.method, c.path, c.body, c.content_type, c.token);
    ASSERT_OK(res);
    EXPECT_EQ(res->status, c.status) << res->body;
    EXPECT_EQ(res->content_type, "application/json");
    StatusOr<Json> body = api::ParseJson(res->body);
    ASSERT_OK(body);
    EXPECT_EQ((*body)["error"]["code"], c.code) << res->body;
    EXPECT_THAT((*body)["error"]["message"].get<std::string>(),
                ::testing::HasSubstr(c.message));
  }
  EXPECT_EQ(snapshot(), before);
  EXPECT_EQ(AuditRows(db), audit_before);
  // And the server is still well.
  ASSERT_OK(teacher.Health());
  EXPECT_EQ((*server)->Terminate(), 0);
}

}  // namespace
}  // namespace engram::testing
