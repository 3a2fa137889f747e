#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>

#include "clients/cpp/engram_client.h"
#include "perception/cloud_io.h"
#include "tests/server/engramd_testing.h"
#include "tests/testing/paths.h"
#include "tests/testing/status_matchers.h"

namespace engram::testing {
namespace {

using ::testing::HasSubstr;

TEST(ClientTest, PathSegmentsArePercentEncoded) {
  EXPECT_EQ(client::EncodePathSegment("mug_2.large-x~"), "mug_2.large-x~");
  EXPECT_EQ(client::EncodePathSegment("a/b c\"'"), "a%2Fb%20c%22%27");
  EXPECT_EQ(client::EncodePathSegment("\xc3\xa0"), "%C3%A0");
}

TEST(ClientTest, NoServerIsUnavailable) {
  client::ClientOptions o;
  o.port = 1;  // nothing listens on port 1 here
  o.timeout_ms = 500;
  client::Client c(o);
  EXPECT_THAT(c.Health(), StatusIs(StatusCode::kUnavailable,
                                   HasSubstr("did not answer GET /healthz")));
}

TEST(ClientTest, ServerErrorsComeBackAsTheSameStatus) {
  TempDir dir;
  StatusOr<std::unique_ptr<EngramdProcess>> server = EngramdProcess::Start(
      dir.File("k.db"), dir.path(), {"--tokens", WriteTokensFile(dir)});
  ASSERT_OK(server);
  client::ClientOptions o;
  o.port = (*server)->port();
  o.token = kTeacherToken;
  client::Client c(o);
  api::TeachViewRequest bad;
  bad.cloud.points = {{0, 0, 0}, {1, 1, 1}};
  EXPECT_THAT(c.TeachView("box", bad),
              StatusIs(StatusCode::kInvalidArgument,
                       HasSubstr("/cloud/data: 2 points; at least 3")));
  EXPECT_THAT(c.DeleteCategory("box"),
              StatusIs(StatusCode::kPermissionDenied, HasSubstr("teacher")));
  client::ClientOptions anon = o;
  anon.token = "";
  client::Client nobody(anon);
  EXPECT_THAT(nobody.ListCategories(), StatusIs(StatusCode::kUnauthenticated));
  // Every encoding the client can send is accepted.
  for (api::CloudEncoding e :
       {api::CloudEncoding::kPoints, api::CloudEncoding::kXyz32,
        api::CloudEncoding::kXyzRgb32}) {
    client::ClientOptions eo = o;
    eo.encoding = e;
    client::Client ce(eo);
    api::TeachViewRequest t;
    t.cloud = ToWire(SyntheticView("box", 3, 300));
    EXPECT_OK(ce.TeachView("box", t)) << api::CloudEncodingName(e);
  }
  // A whole PCD file (binary_compressed, with colours) is a cloud too.
  perception::PointCloud coloured = SyntheticView("box", 4, 300);
  coloured.colors.assign(coloured.size(), {200, 10, 10});
  StatusOr<std::string> pcd = perception::EncodePcd(coloured);
  ASSERT_OK(pcd);
  api::WireCloud file;
  file.frame = "kinect_rgb";
  file.pcd = *pcd;
  const api::Json body = {
      {"cloud", api::EncodeCloud(file, api::CloudEncoding::kPcd)}};
  StatusOr<client::RawResponse> taught =
      c.Send("POST", "/v1/categories/box/views", body.dump());
  ASSERT_OK(taught);
  EXPECT_EQ(taught->status, 201) << taught->body;
  StatusOr<api::Json> box = c.GetCategory("box");
  ASSERT_OK(box);
  EXPECT_EQ((*box)["view_list"].back()["frame"], "kinect_rgb");
  EXPECT_EQ((*box)["view_list"].back()["points"], coloured.size());
  // Admins issue tokens; the new token works at once.
  client::ClientOptions ao = o;
  ao.token = kAdminToken;
  client::Client admin(ao);
  StatusOr<api::Json> issued = admin.CreateToken("r3", "robot");
  ASSERT_OK(issued);
  client::ClientOptions ro = o;
  ro.token = (*issued)["token"].get<std::string>();
  client::Client r3(ro);
  StatusOr<api::Json> info = r3.Info();
  ASSERT_OK(info);
  EXPECT_EQ((*info)["principal"]["name"], "r3");
  EXPECT_EQ((*info)["principal"]["role"], "robot");
  StatusOr<std::string> metrics = r3.Metrics();
  ASSERT_OK(metrics);
  EXPECT_THAT(*metrics, HasSubstr("engram_knowledge_views 4"));
}

TEST(CurlWalkthroughTest, TheReadmeStepsRunAgainstALiveServer) {
  if (std::system("command -v curl > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "curl is not installed (scripts/install_deps.sh adds it)";
  }
  TempDir dir;
  StatusOr<std::unique_ptr<EngramdProcess>> server = EngramdProcess::Start(
      dir.File("k.db"), dir.path(), {"--tokens", WriteTokensFile(dir)});
  ASSERT_OK(server);
  const std::string command =
      "ENGRAM_URL=http://127.0.0.1:" + std::to_string((*server)->port()) +
      " ENGRAM_TOKEN=" + kTeacherToken +
      " ENGRAM=" + ::engram::testing::BinaryDir() + "/tools/engram bash " +
      ::engram::testing::SourceDir() + "/clients/curl/walkthrough.sh 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string output;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) {
    output.append(buf.data(), n);
  }
  const int rc = pclose(pipe);
  ASSERT_EQ(rc, 0) << output;
  EXPECT_THAT(output, HasSubstr("\"category\":\"box\""));
  EXPECT_THAT(output, HasSubstr("\"correction\":true"));
  EXPECT_THAT(output, HasSubstr("\"template_id\":1"));
  EXPECT_THAT(output, HasSubstr("\"found\":true"));
  EXPECT_THAT(output, HasSubstr("bundle: 7 views"));
  EXPECT_THAT(output, HasSubstr("engram_knowledge_views 7"));
  // The scene steps: a generated scene's three objects with TrackIDs, the
  // world model, and teaching and asking by TrackID.
  EXPECT_THAT(output, HasSubstr("frame 1 objects: [(1, "));
  EXPECT_THAT(output,
              HasSubstr("world model of r1 at frame 1 tracks [1, 2, 3]"));
  EXPECT_THAT(output, HasSubstr("\"robots\":[{"));
  EXPECT_THAT(output,
              HasSubstr("\"category\":\"cereal_box\",\"category_views\":1"));
}

}  // namespace
}  // namespace engram::testing
