// Concurrency: 16 client threads ask and teach at once for 30 s (the
// soak engramd is held to; ENGRAM_CONCURRENCY_SECONDS overrides it). No request
// may fail, and every category's view count must equal the teaches it was
// acknowledged (no lost update).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <map>
#include <mutex>
#include <thread>

#include "clients/cpp/engram_client.h"
#include "tests/server/engramd_testing.h"
#include "tests/testing/status_matchers.h"

namespace engram::testing {
namespace {

double TestSeconds() {
  const char* env = std::getenv("ENGRAM_CONCURRENCY_SECONDS");
  return env != nullptr ? std::atof(env) : 30.0;
}

TEST(ConcurrencyTest, SixteenClientsAskAndTeachWithoutErrorsOrLostUpdates) {
  constexpr int kThreads = 16;
  const std::vector<std::string> kinds = {"box", "can", "mug"};
  TempDir dir;
  const std::string tokens = WriteTokensFile(dir);
  StatusOr<std::unique_ptr<EngramdProcess>> server = EngramdProcess::Start(
      dir.File("engram.db"), dir.path(), {"--tokens", tokens});
  ASSERT_OK(server);
  const int port = (*server)->port();

  // Seed knowledge so that asks have something to answer from the start.
  std::map<std::string, int> expected_views;
  {
    client::ClientOptions o;
    o.port = port;
    o.token = kTeacherToken;
    client::Client c(o);
    for (const std::string& kind : kinds) {
      api::TeachViewRequest t;
      t.cloud = ToWire(SyntheticView(kind, 1, 400));
      ASSERT_OK(c.TeachView(kind, t));
      ++expected_views[kind];
    }
  }
  // Pre-built bodies: the clients measure the server, not cloud synthesis.
  std::vector<api::WireCloud> clouds;
  for (int i = 0; i < 24; ++i) {
    clouds.push_back(
        ToWire(SyntheticView(kinds[static_cast<size_t>(i) % 3],
                             static_cast<uint64_t>(200 + i), 400)));
  }

  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::nanoseconds>(
                            std::chrono::duration<double>(TestSeconds()));
  std::mutex mu;
  std::vector<std::string> errors;
  std::map<std::string, int> taught;
  std::atomic<int> asks{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      client::ClientOptions o;
      o.port = port;
      // A quarter of the threads teach (durable commits are the slow path),
      // the rest ask.
      const bool teacher = t % 4 == 0;
      o.token = teacher ? kTeacherToken : kRobotToken;
      client::Client c(o);
      std::map<std::string, int> mine;
      size_t i = static_cast<size_t>(t);
      while (std::chrono::steady_clock::now() < deadline) {
        const api::WireCloud& cloud = clouds[i++ % clouds.size()];
        Status s;
        if (teacher) {
          const std::string kind = kinds[(i + static_cast<size_t>(t)) % 3];
          api::TeachViewRequest r;
          r.cloud = cloud;
          r.correction = i % 5 == 0;
          StatusOr<api::TeachViewResponse> out = c.TeachView(kind, r);
          s = out.status();
          if (out.ok()) ++mine[kind];
        } else {
          api::RecognizeRequest r;
          r.cloud = cloud;
          StatusOr<api::RecognizeResponse> out = c.Recognize(r);
          s = out.status();
          if (out.ok() && !out->category) s = InternalError("no category");
          if (out.ok()) asks.fetch_add(1);
        }
        if (!s.ok()) {
          std::lock_guard<std::mutex> lock(mu);
          errors.push_back(s.ToString());
          if (errors.size() > 20) return;
        }
      }
      std::lock_guard<std::mutex> lock(mu);
      for (const auto& [k, n] : mine) taught[k] += n;
    });
  }
  for (std::thread& th : threads) th.join();
  EXPECT_TRUE(errors.empty())
      << errors.size()
      << " errors, first: " << (errors.empty() ? "" : errors[0]);
  EXPECT_GT(asks.load(), 0);

  client::ClientOptions o;
  o.port = port;
  o.token = kReaderToken;
  client::Client reader(o);
  StatusOr<api::CategoryList> list = reader.ListCategories();
  ASSERT_OK(list);
  uint64_t total = 0;
  for (const api::CategorySummary& c : list->categories) {
    EXPECT_EQ(static_cast<int>(c.views),
              expected_views[c.name] + taught[c.name])
        << c.name;
    total += c.views;
  }
  EXPECT_EQ(list->total_views, total);
  EXPECT_GT(total, 3u);
  // The database agrees after a restart.
  EXPECT_EQ((*server)->Terminate(), 0);
  StatusOr<std::unique_ptr<EngramdProcess>> again = EngramdProcess::Start(
      dir.File("engram.db"), dir.path(), {"--tokens", tokens});
  ASSERT_OK(again);
  o.port = (*again)->port();
  client::Client reader2(o);
  StatusOr<api::CategoryList> list2 = reader2.ListCategories();
  ASSERT_OK(list2);
  EXPECT_EQ(list2->total_views, total);
  std::printf("concurrency: %d asks and %llu teaches in %.0f s\n", asks.load(),
              static_cast<unsigned long long>(total - 3), TestSeconds());
}

}  // namespace
}  // namespace engram::testing
