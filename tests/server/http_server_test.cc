// HttpServer in process: Bind, Serve and Stop called from different threads,
// as engramd_main calls them (a signal thread stops the serving thread).
#include "server/http_server.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <future>
#include <memory>

#include "server/auth.h"
#include "server/knowledge_service.h"
#include "server/log.h"
#include "server/scene_service.h"
#include "storage/sqlite_store.h"
#include "tests/server/engramd_testing.h"
#include "tests/testing/status_matchers.h"
#include "tests/testing/temp_dir.h"

namespace engram::server {
namespace {

using ::engram::testing::TempDir;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

// The components engramd_main builds, on a fresh database, with the log
// thrown away.
class HttpServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto store = storage::OpenSqliteStore(dir_.File("k.db"));
    ASSERT_OK(store);
    store_ = std::move(*store);
    auto service = KnowledgeService::Open(store_.get(), ServiceOptions{});
    ASSERT_OK(service);
    service_ = std::move(*service);
    scenes_ = std::make_unique<SceneService>(service_.get());
    auto tokens = TokenRegistry::Load(store_.get());
    ASSERT_OK(tokens);
    tokens_ = std::move(*tokens);
    null_ = std::fopen("/dev/null", "w");
    log_ = std::make_unique<Logger>(null_);
  }
  void TearDown() override {
    if (null_ != nullptr) std::fclose(null_);
  }

  std::unique_ptr<HttpServer> NewServer(bool no_auth = false) {
    HttpOptions options;
    options.port = 0;
    options.access_log = false;
    options.no_auth = no_auth;
    return std::make_unique<HttpServer>(service_.get(), scenes_.get(),
                                        tokens_.get(), log_.get(), options);
  }

  // Serve() on its own thread; true if it returned within 20 s. If it did
  // not, stops it once more so that the test can end.
  static bool ServeReturns(HttpServer& server, Status* served) {
    auto serving =
        std::async(std::launch::async, [&] { return server.Serve(); });
    if (serving.wait_for(std::chrono::seconds(20)) !=
        std::future_status::ready) {
      server.Stop();
      *served = serving.get();
      return false;
    }
    *served = serving.get();
    return true;
  }

  TempDir dir_;
  std::unique_ptr<storage::KnowledgeStore> store_;
  std::unique_ptr<KnowledgeService> service_;
  std::unique_ptr<SceneService> scenes_;
  std::unique_ptr<TokenRegistry> tokens_;
  FILE* null_ = nullptr;
  std::unique_ptr<Logger> log_;
};

// engramd writes its port file before it serves: a SIGTERM sent as soon as
// the file appears reaches Stop() before Serve() runs its accept loop.
TEST_F(HttpServerTest, SigtermRightAfterThePortFileIsNotLost) {
  std::unique_ptr<HttpServer> server = NewServer();
  ASSERT_OK(server->Bind());
  server->Stop();
  Status served;
  EXPECT_TRUE(ServeReturns(*server, &served))
      << "Serve() kept serving after a Stop() that came before it";
  EXPECT_OK(served);
}

TEST_F(HttpServerTest, StopRacingServeAlwaysStops) {
  for (int i = 0; i < 10; ++i) {
    std::unique_ptr<HttpServer> server = NewServer();
    ASSERT_OK(server->Bind());
    auto serving =
        std::async(std::launch::async, [&] { return server->Serve(); });
    server->Stop();
    if (serving.wait_for(std::chrono::seconds(20)) !=
        std::future_status::ready) {
      server->Stop();
      ADD_FAILURE() << "round " << i << ": Serve() did not stop";
    }
    EXPECT_OK(serving.get());
  }
}

// A teach request as bytes, for RawExchange (which shows the headers).
std::string TeachRequest(const std::string& category, uint64_t seed) {
  api::TeachViewRequest teach;
  teach.cloud = testing::ToWire(testing::SyntheticView("box", seed, 300));
  const std::string body =
      api::ToJson(teach, api::CloudEncoding::kXyz32).dump();
  return "POST /v1/categories/" + category +
         "/views HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n"
         "Content-Type: application/json\r\nContent-Length: " +
         std::to_string(body.size()) + "\r\n\r\n" + body;
}

// SQLite's "database or disk is full" and "attempt to write a readonly
// database" reached clients as 413 and 400 with SQLite's own text. A file
// size limit on this process makes every write of the database fail as a
// full disk would (a full file system cannot be made here).
TEST_F(HttpServerTest, StoreThatCannotWriteIsA503WithAGenericMessage) {
  std::unique_ptr<HttpServer> server = NewServer(/*no_auth=*/true);
  StatusOr<int> port = server->Bind();
  ASSERT_OK(port);
  auto serving =
      std::async(std::launch::async, [&] { return server->Serve(); });
  EXPECT_THAT(testing::RawExchange(*port, TeachRequest("box", 1)),
              StartsWith("HTTP/1.1 201"));

  signal(SIGXFSZ, SIG_IGN);
  rlimit saved{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &saved), 0);
  rlimit tiny = saved;
  tiny.rlim_cur = 4096;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &tiny), 0);
  const std::string refused =
      testing::RawExchange(*port, TeachRequest("can", 2));
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &saved), 0);
  EXPECT_THAT(refused, StartsWith("HTTP/1.1 503"));
  EXPECT_THAT(refused, HasSubstr("Retry-After: 1"));
  EXPECT_THAT(refused, HasSubstr("retry later"));
  EXPECT_THAT(refused, Not(HasSubstr("sqlite")));

  // The disk has room again: the same request succeeds, and the refused one
  // left nothing behind.
  EXPECT_THAT(testing::RawExchange(*port, TeachRequest("can", 2)),
              StartsWith("HTTP/1.1 201"));
  EXPECT_EQ(service_->Summary().views, 2u);
  EXPECT_EQ(store_->Counts()->views, 2u);
  server->Stop();
  EXPECT_OK(serving.get());
}

}  // namespace
}  // namespace engram::server
