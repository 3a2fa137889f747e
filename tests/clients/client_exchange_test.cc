// Client::last_exchange() (the last request and its answer as they went)
// and ClientOptions::send_colors, against a live engramd.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "clients/cpp/engram_client.h"
#include "tests/server/engramd_testing.h"
#include "tests/testing/status_matchers.h"

namespace engram::testing {
namespace {

using ::testing::HasSubstr;

client::ClientOptions OptionsFor(const EngramdProcess& server,
                                 const std::string& token) {
  client::ClientOptions o;
  o.port = server.port();
  o.token = token;
  return o;
}

TEST(ClientExchangeTest, NoServerLeavesNoAnswer) {
  client::ClientOptions o;
  o.port = 1;  // nothing listens on port 1 here
  o.timeout_ms = 500;
  client::Client c(o);
  EXPECT_THAT(c.ListCategories(), StatusIs(StatusCode::kUnavailable));
  EXPECT_EQ(c.last_exchange().method, "GET");
  EXPECT_EQ(c.last_exchange().path, "/v1/categories");
  EXPECT_EQ(c.last_exchange().response.status, 0);
  EXPECT_EQ(c.last_exchange().response.body, "");
}

TEST(ClientExchangeTest, KeepsTheLastRequestAndItsAnswer) {
  TempDir dir;
  StatusOr<std::unique_ptr<EngramdProcess>> server = EngramdProcess::Start(
      dir.File("k.db"), dir.path(), {"--tokens", WriteTokensFile(dir)});
  ASSERT_OK(server);
  client::Client teacher(OptionsFor(**server, kTeacherToken));

  // A typed answer: the exchange holds the JSON it was parsed from.
  api::TeachViewRequest teach;
  teach.cloud = ToWire(SyntheticView("mug", 1, 300));
  StatusOr<api::TeachViewResponse> taught = teacher.TeachView("mug.2", teach);
  ASSERT_OK(taught);
  const client::Exchange& sent = teacher.last_exchange();
  EXPECT_EQ(sent.method, "POST");
  EXPECT_EQ(sent.path, "/v1/categories/mug.2/views");
  EXPECT_EQ(sent.response.status, 201);
  EXPECT_THAT(sent.response.content_type, HasSubstr("application/json"));
  StatusOr<api::Json> body = api::ParseJson(sent.response.body);
  ASSERT_OK(body);
  EXPECT_EQ((*body)["category"], "mug.2");
  EXPECT_EQ((*body)["view_id"], taught->view_id);

  // The same GET through Send and through the typed method: the same bytes.
  StatusOr<client::RawResponse> raw = teacher.Send("GET", "/v1/categories");
  ASSERT_OK(raw);
  ASSERT_OK(teacher.ListCategories());
  EXPECT_EQ(teacher.last_exchange().response.body, raw->body);
  EXPECT_EQ(teacher.last_exchange().path, "/v1/categories");

  // An error the server sent: its HTTP status, the Status it decodes to.
  EXPECT_THAT(teacher.DeleteCategory("mug.2"),
              StatusIs(StatusCode::kPermissionDenied));
  EXPECT_EQ(teacher.last_exchange().method, "DELETE");
  EXPECT_EQ(teacher.last_exchange().path, "/v1/categories/mug.2");
  EXPECT_EQ(teacher.last_exchange().response.status, 403);
  EXPECT_THAT(teacher.last_exchange().response.body, HasSubstr("teacher"));

  // A request the client refuses sends nothing and leaves no answer.
  EXPECT_THAT(teacher.GetObject("r1", -1),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("track_id")));
  EXPECT_EQ(teacher.last_exchange().method, "");
  EXPECT_EQ(teacher.last_exchange().response.status, 0);

  // LatestScene records its request too: a robot that has sent no scene
  // is the server's 404.
  client::Client robot(OptionsFor(**server, kRobotToken));
  EXPECT_THAT(robot.LatestScene("r1"), StatusIs(StatusCode::kNotFound));
  EXPECT_EQ(robot.last_exchange().path, "/v1/robots/r1/scene");
  EXPECT_EQ(robot.last_exchange().response.status, 404);
}

TEST(ClientExchangeTest, SendColorsKeepsAColouredCloudsColours) {
  TempDir dir;
  StatusOr<std::unique_ptr<EngramdProcess>> server = EngramdProcess::Start(
      dir.File("k.db"), dir.path(), {"--tokens", WriteTokensFile(dir)});
  ASSERT_OK(server);
  api::TeachViewRequest coloured;
  coloured.cloud = ToWire(SyntheticView("box", 2, 300));
  coloured.cloud.colors.assign(coloured.cloud.points.size(), {200, 10, 30});
  api::TeachViewRequest plain;
  plain.cloud = ToWire(SyntheticView("box", 3, 300));

  client::ClientOptions o = OptionsFor(**server, kAdminToken);
  client::Client by_default(o);
  ASSERT_OK(by_default.TeachView("box", coloured));  // colours dropped
  o.send_colors = true;
  client::Client with_colors(o);
  ASSERT_OK(with_colors.TeachView("box", coloured));  // colours kept
  ASSERT_OK(with_colors.TeachView("box", plain));     // none to keep

  // The export bundle writes a view with colours as xyzrgb32.
  StatusOr<api::Json> bundle = with_colors.Export();
  ASSERT_OK(bundle);
  const api::Json& views = (*bundle)["views"];
  ASSERT_EQ(views.size(), 3u);
  EXPECT_EQ(views[0]["cloud"]["encoding"], "xyz32");
  EXPECT_EQ(views[1]["cloud"]["encoding"], "xyzrgb32");
  EXPECT_EQ(views[2]["cloud"]["encoding"], "xyz32");
  StatusOr<api::WireCloud> kept = api::DecodeCloud(views[1]["cloud"], "");
  ASSERT_OK(kept);
  ASSERT_EQ(kept->colors.size(), coloured.cloud.points.size());
  EXPECT_EQ(kept->colors.front(), (std::array<uint8_t, 3>{200, 10, 30}));
}

}  // namespace
}  // namespace engram::testing
