// The routes the web console needs beyond the use cases (docs/web.md),
// against the real engramd: GET /v1/whoami (name, role, what it may do),
// GET /v1/audit (newest first, paged with before=), GET
// /v1/categories/{name}/views (a few stored views as thinned xyz32 points),
// and the console's files at / and /assets/ (content types, a page saying
// how to build it when the directory is missing, no path escapes).
#include <arpa/inet.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "api/base64.h"
#include "clients/cpp/engram_client.h"
#include "server/config.h"
#include "tests/server/engramd_testing.h"
#include "tests/testing/paths.h"
#include "tests/testing/status_matchers.h"

namespace engram::testing {
namespace {

using api::Json;
using ::testing::HasSubstr;
using ::testing::StartsWith;

Json BodyOf(const client::RawResponse& r) { return Json::parse(r.body); }

class ConsoleRoutesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    web_ = dir_.File("web");
    std::filesystem::create_directories(web_ + "/assets");
    std::ofstream(web_ + "/index.html") << "<!doctype html><title>x</title>";
    std::ofstream(web_ + "/assets/index-abc123.js") << "console.log(1);";
    std::ofstream(web_ + "/assets/index-abc123.css") << "body{}";
    std::ofstream(dir_.File("secret.txt")) << "not for the web";
    auto server = EngramdProcess::Start(
        dir_.File("engram.db"), dir_.path(),
        {"--tokens", WriteTokensFile(dir_), "--web-root", web_});
    ASSERT_OK(server.status());
    server_ = *std::move(server);
  }

  client::RawResponse Get(const std::string& path,
                          const std::string& token = kReaderToken) {
    client::Client c = ClientOn(server_->port(), token);
    StatusOr<client::RawResponse> r = c.Send("GET", path, "", "", token);
    KS_CHECK(r.ok()) << r.status().ToString();
    return *r;
  }

  void Teach(const std::string& category, uint64_t seed) {
    client::Client teacher = ClientOn(server_->port(), kTeacherToken);
    api::TeachViewRequest r;
    r.cloud = ToWire(SyntheticView("mug", seed, 900));
    ASSERT_OK(teacher.TeachView(category, r).status());
  }

  TempDir dir_;
  std::string web_;
  std::unique_ptr<EngramdProcess> server_;
};

TEST_F(ConsoleRoutesTest, WhoamiNamesTheTokenAndWhatItsRoleMay) {
  const Json reader = BodyOf(Get("/v1/whoami", kReaderToken));
  EXPECT_EQ(reader["name"], "viewer");
  EXPECT_EQ(reader["role"], "reader");
  EXPECT_EQ(reader["may"]["ask"], true);
  EXPECT_EQ(reader["may"]["plan"], false);
  EXPECT_EQ(reader["may"]["teach"], false);
  EXPECT_EQ(reader["may"]["admin"], false);
  const Json teacher = BodyOf(Get("/v1/whoami", kTeacherToken));
  EXPECT_EQ(teacher["name"], "tom");
  EXPECT_EQ(teacher["may"]["teach"], true);
  EXPECT_EQ(teacher["may"]["admin"], false);
  const Json robot = BodyOf(Get("/v1/whoami", kRobotToken));
  EXPECT_EQ(robot["may"]["plan"], true);
  EXPECT_EQ(robot["may"]["teach"], false);
  EXPECT_EQ(BodyOf(Get("/v1/whoami", kAdminToken))["may"]["admin"], true);

  const client::RawResponse none = Get("/v1/whoami", "");
  EXPECT_EQ(none.status, 401);
  EXPECT_EQ(BodyOf(none)["error"]["code"], "UNAUTHENTICATED");
}

TEST_F(ConsoleRoutesTest, AuditIsNewestFirstAndPagesBackwards) {
  Teach("mug", 1);
  Teach("mug", 2);
  Teach("cup", 3);
  const client::RawResponse first = Get("/v1/audit?limit=2", kTeacherToken);
  ASSERT_EQ(first.status, 200) << first.body;
  const Json page = BodyOf(first);
  ASSERT_EQ(page["entries"].size(), 2u);
  EXPECT_EQ(page["entries"][0]["action"], "teach_view");
  EXPECT_EQ(page["entries"][0]["subject"], "cup");
  EXPECT_EQ(page["entries"][0]["actor"], "tom");
  EXPECT_TRUE(page["entries"][0]["detail"].is_object());
  const int64_t newest = page["entries"][0]["id"];
  const int64_t second = page["entries"][1]["id"];
  EXPECT_GT(newest, second);
  ASSERT_TRUE(page["next_before"].is_number());
  EXPECT_EQ(page["next_before"].get<int64_t>(), second);

  // The next page starts below the last id of this one; the whole log
  // (tokens from the file, three views) is read back without repeats.
  std::vector<int64_t> ids = {newest, second};
  Json next = page["next_before"];
  while (next.is_number()) {
    const Json more = BodyOf(
        Get("/v1/audit?limit=2&before=" + std::to_string(next.get<int64_t>()),
            kAdminToken));
    for (const Json& e : more["entries"]) ids.push_back(e["id"]);
    next = more["next_before"];
  }
  for (size_t i = 1; i < ids.size(); ++i) EXPECT_LT(ids[i], ids[i - 1]);
  EXPECT_EQ(ids.back(), 1);
  EXPECT_GE(ids.size(), 7u);  // 4 tokens + 3 views, maybe settings.
}

TEST_F(ConsoleRoutesTest, AuditRefusesReadersAndBadParameters) {
  const client::RawResponse reader = Get("/v1/audit", kReaderToken);
  EXPECT_EQ(reader.status, 403);
  EXPECT_EQ(BodyOf(reader)["error"]["code"], "PERMISSION_DENIED");
  for (const std::string bad :
       {"limit=0", "limit=abc", "limit=1001", "before=-3", "limit="}) {
    const client::RawResponse r = Get("/v1/audit?" + bad, kTeacherToken);
    EXPECT_EQ(r.status, 400) << bad;
    const std::string field = bad.substr(0, bad.find('='));
    EXPECT_THAT(BodyOf(r)["error"]["message"].get<std::string>(),
                StartsWith("/" + field))
        << bad;
  }
}

TEST_F(ConsoleRoutesTest, CategoryViewsAnswerTheNewestViewsAsThinnedPoints) {
  Teach("mug", 1);
  Teach("mug", 2);
  Teach("mug", 3);
  const client::RawResponse r =
      Get("/v1/categories/mug/views?limit=2&points=100");
  ASSERT_EQ(r.status, 200) << r.body;
  const Json out = BodyOf(r);
  EXPECT_EQ(out["name"], "mug");
  EXPECT_EQ(out["views"], 3);
  ASSERT_EQ(out["view_list"].size(), 2u);
  EXPECT_GT(out["view_list"][0]["id"].get<int64_t>(),
            out["view_list"][1]["id"].get<int64_t>());
  const Json& v = out["view_list"][0];
  EXPECT_EQ(v["taught_by"], "tom");
  EXPECT_GT(v["points"].get<int>(), 100);
  EXPECT_EQ(v["cloud"]["encoding"], "xyz32");
  EXPECT_EQ(v["cloud"]["count"], 100);
  StatusOr<std::string> bytes =
      api::Base64Decode(v["cloud"]["data"].get<std::string>());
  ASSERT_OK(bytes.status());
  ASSERT_EQ(bytes->size(), 100u * 12);
  // The points are the view's: within the synthetic mug's reach.
  for (size_t i = 0; i < 100; ++i) {
    float p[3];
    std::memcpy(p, bytes->data() + i * 12, 12);
    EXPECT_TRUE(std::isfinite(p[0]) && std::isfinite(p[1]) &&
                std::isfinite(p[2]));
    EXPECT_LT(std::abs(p[2]), 0.5f);
  }

  EXPECT_EQ(Get("/v1/categories/bowl/views").status, 404);
  const client::RawResponse bad = Get("/v1/categories/mug/views?limit=51");
  EXPECT_EQ(bad.status, 400);
  EXPECT_THAT(BodyOf(bad)["error"]["message"].get<std::string>(),
              HasSubstr("/limit"));
  // The category itself still answers at its own route.
  EXPECT_EQ(BodyOf(Get("/v1/categories/mug"))["views"], 3);
}

TEST_F(ConsoleRoutesTest, ServesTheConsoleFilesWithTheirContentTypes) {
  const client::RawResponse index = Get("/", "");
  EXPECT_EQ(index.status, 200);
  EXPECT_THAT(index.content_type, StartsWith("text/html"));
  EXPECT_THAT(index.body, HasSubstr("<title>x</title>"));
  const client::RawResponse js = Get("/assets/index-abc123.js", "");
  EXPECT_EQ(js.status, 200);
  EXPECT_THAT(js.content_type, StartsWith("text/javascript"));
  EXPECT_EQ(js.body, "console.log(1);");
  EXPECT_THAT(Get("/assets/index-abc123.css", "").content_type,
              StartsWith("text/css"));
  EXPECT_EQ(Get("/assets/missing.js", "").status, 404);
  std::filesystem::create_directories(web_ + "/assets/folder.js");
  EXPECT_EQ(Get("/assets/folder.js", "").status, 404);
  // Nothing outside the web root: the route admits no '/', and '..' is
  // refused.
  EXPECT_EQ(Get("/assets/../secret.txt", "").status, 404);
  EXPECT_EQ(Get("/assets/..", "").status, 404);
  EXPECT_EQ(Get("/secret.txt", "").status, 404);
}

// The head (status line and headers) of the answer to a GET sent over a
// plain socket with the given Accept-Encoding (the C++ client offers none).
std::string RawGet(int port, const std::string& path,
                   const std::string& accept_encoding) {
  const std::string answer = RawExchange(
      port, "GET " + path +
                " HTTP/1.1\r\nHost: localhost\r\nAccept-Encoding: " +
                accept_encoding + "\r\nConnection: close\r\n\r\n");
  return answer.substr(0, answer.find("\r\n\r\n"));
}

TEST_F(ConsoleRoutesTest, BrowsersOfferingBrotliGetGzip) {
  // Brotli at cpp-httplib's quality costs seconds per megabyte; a browser
  // always offers it.
  const std::string head =
      RawGet(server_->port(), "/", "gzip, deflate, br, zstd");
  EXPECT_THAT(head, StartsWith("HTTP/1.1 200"));
  EXPECT_THAT(head, HasSubstr("Content-Encoding: gzip"));
  EXPECT_THAT(RawGet(server_->port(), "/", "br"),
              ::testing::Not(HasSubstr("Content-Encoding")));
}

TEST_F(ConsoleRoutesTest, DisplaySceneIsNeverCompressed) {
  // Base64 floats hardly shrink, and gzip costs more than the bytes save.
  // (Unauthenticated: the 401 answers show what the encoding would be.)
  EXPECT_THAT(RawGet(server_->port(), "/v1/whoami", "gzip"),
              HasSubstr("Content-Encoding: gzip"));
  const std::string head =
      RawGet(server_->port(), "/v1/robots/r1/scene", "gzip, deflate, br");
  EXPECT_THAT(head, StartsWith("HTTP/1.1 401"));
  EXPECT_THAT(head, ::testing::Not(HasSubstr("Content-Encoding")));
}

TEST(ConsoleConfigTest, WebRootDefaultsToThisBuildsConsole) {
  StatusOr<server::ServerConfig> c = server::ParseServerFlags({});
  ASSERT_OK(c.status());
  EXPECT_EQ(c->web_root, ::engram::testing::BinaryDir() + "/web/dist");
  c = server::ParseServerFlags({"--web-root", "/srv/console"});
  ASSERT_OK(c.status());
  EXPECT_EQ(c->web_root, "/srv/console");
  EXPECT_THAT(server::ParseServerFlags({"--web-root", ""}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("--web-root")));
}

TEST(ConsoleRoutesMissingTest, WithoutABuiltConsoleTheRootSaysHowToBuildIt) {
  TempDir dir;
  auto server =
      EngramdProcess::Start(dir.File("engram.db"), dir.path(),
                            {"--no-auth", "--web-root", dir.File("nothing")});
  ASSERT_OK(server.status());
  client::Client c = ClientOn((*server)->port(), "");
  StatusOr<client::RawResponse> r = c.Send("GET", "/", "", "", "");
  ASSERT_OK(r.status());
  EXPECT_EQ(r->status, 404);
  EXPECT_THAT(r->content_type, StartsWith("text/plain"));
  EXPECT_THAT(r->body, HasSubstr("not built"));
  EXPECT_THAT(r->body, HasSubstr("scripts/build.sh"));
  EXPECT_THAT(r->body, HasSubstr(dir.File("nothing")));
}

}  // namespace
}  // namespace engram::testing
