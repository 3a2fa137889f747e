// Replicas of one PostgreSQL knowledge base, end to end: real engramd
// processes on a private PostgreSQL server (tests/testing/postgres_cluster.h)
// that learn each other's changes through the change log
// (server/replication.h), agree byte for byte, wait for a change when asked
// (X-Engram-After-Change), say when they are ready (GET /readyz), and keep
// answering reads while the database is down.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "clients/cpp/engram_client.h"
#include "tests/server/engramd_testing.h"
#include "tests/server/fleet_testing.h"
#include "tests/testing/postgres_cluster.h"
#include "tests/testing/status_matchers.h"

namespace engram::testing {
namespace {

using ::testing::HasSubstr;

using Clock = std::chrono::steady_clock;

api::RecognizeRequest Ask(const std::string& kind, uint64_t seed) {
  api::RecognizeRequest ask;
  ask.cloud = ToWire(SyntheticView(kind, seed));
  return ask;
}

Status Teach(client::Client& teacher, const std::string& category,
             const std::string& kind, uint64_t seed) {
  api::TeachViewRequest teach;
  teach.cloud = ToWire(SyntheticView(kind, seed));
  return teacher.TeachView(category, teach).status();
}

// GET /readyz: the status code, and the body.
std::pair<int, std::string> Ready(int port) {
  client::Client c = ClientOn(port, "");
  StatusOr<client::RawResponse> r = c.Send("GET", "/readyz");
  if (!r.ok()) return {0, r.status().ToString()};
  return {r->status, r->body};
}

TEST(ReplicationTest, WhatOneReplicaIsTaughtTheOtherAnswersAlike) {
  TempDir dir;
  const std::string tokens = WriteTokensFile(dir);
  StatusOr<std::string> db = SharedPostgresCluster().NewDatabase();
  ASSERT_OK(db);
  auto a = EngramdProcess::Start(*db, dir.path(), {"--tokens", tokens});
  ASSERT_OK(a);
  auto b = EngramdProcess::Start(
      *db, dir.path(),
      {"--tokens", tokens, "--after-change-timeout-ms", "3000"});
  ASSERT_OK(b);

  client::Client teacher = ClientOn((*a)->port(), kTeacherToken);
  int64_t previous = 0;
  for (const std::string kind : {"box", "can", "cone"}) {
    for (uint64_t seed = 1; seed <= 3; ++seed) {
      ASSERT_OK(Teach(teacher, kind, kind, seed));
      // Every write answer names its change, and the changes grow.
      EXPECT_GT(teacher.last_change(), previous);
      previous = teacher.last_change();
    }
  }
  ASSERT_OK(TeachSideGrasp(teacher));

  // With the change of the last teach, the other replica's first answer
  // already has it.
  client::Client robot_b = ClientOn((*b)->port(), kRobotToken);
  robot_b.ReadAfter(teacher.last_change());
  StatusOr<api::RecognizeResponse> r = robot_b.Recognize(Ask("cone", 77));
  ASSERT_OK(r);
  ASSERT_TRUE(r->category.has_value());
  EXPECT_EQ(*r->category, "cone");
  StatusOr<api::CategoryList> categories = robot_b.ListCategories();
  ASSERT_OK(categories);
  EXPECT_EQ(categories->total_views, 9u);

  // Both replicas give the same answers, byte for byte.
  client::Client robot_a = ClientOn((*a)->port(), kRobotToken);
  EXPECT_EQ(FixedAnswers(robot_a), FixedAnswers(robot_b));

  // Without the header, the other replica learns it by itself (its
  // replication thread is woken by the commit's notification).
  ASSERT_OK(Teach(teacher, "plate", "plate", 1));
  ASSERT_OK(Teach(teacher, "plate", "plate", 2));
  client::Client plain_b = ClientOn((*b)->port(), kRobotToken);
  bool seen = false;
  for (const auto deadline = Clock::now() + std::chrono::seconds(10);
       !seen && Clock::now() < deadline;) {
    StatusOr<api::CategoryList> listed = plain_b.ListCategories();
    ASSERT_OK(listed);
    seen = listed->total_views == 11;
    if (!seen) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_TRUE(seen) << "replica B never applied the plate views";
  EXPECT_EQ(FixedAnswers(robot_a), FixedAnswers(plain_b));

  // Both are ready, and say how far they are.
  for (int port : {(*a)->port(), (*b)->port()}) {
    const auto [status, body] = Ready(port);
    EXPECT_EQ(status, 200) << body;
    EXPECT_THAT(body, HasSubstr("\"status\":\"ready\""));
    EXPECT_THAT(body, HasSubstr("\"applied_change\":" +
                                std::to_string(teacher.last_change())));
  }

  // A change no replica has made yet: 503 after the bound, with
  // Retry-After and how far the replica is; a header that is not a change
  // id is 400 naming it.
  client::Client ahead = ClientOn((*b)->port(), kRobotToken);
  ahead.ReadAfter(teacher.last_change() + 1000);
  EXPECT_THAT(ahead.ListCategories(), StatusIs(StatusCode::kUnavailable));
  EXPECT_EQ(ahead.last_exchange().response.status, 503);
  EXPECT_THAT(ahead.last_exchange().response.body,
              HasSubstr("has applied changes up to " +
                        std::to_string(teacher.last_change())));
  const std::string raw = RawExchange(
      (*b)->port(),
      "GET /v1/categories HTTP/1.1\r\nHost: localhost\r\nAuthorization: "
      "Bearer " +
          std::string(kRobotToken) +
          "\r\nX-Engram-After-Change: soon\r\nConnection: close\r\n\r\n");
  EXPECT_THAT(raw, HasSubstr("HTTP/1.1 400"));
  EXPECT_THAT(raw, HasSubstr("X-Engram-After-Change"));

  // A deletion travels too.
  client::Client admin = ClientOn((*a)->port(), kAdminToken);
  ASSERT_OK(admin.DeleteCategory("plate"));
  robot_b.ReadAfter(admin.last_change());
  categories = robot_b.ListCategories();
  ASSERT_OK(categories);
  EXPECT_EQ(categories->total_views, 9u);
  EXPECT_EQ(FixedAnswers(robot_a), FixedAnswers(robot_b));
}

// A replica started while another serves is ready only once it has caught
// up; started on a knowledge base taught before, it answers as the first.
TEST(ReplicationTest, AReplicaStartedLaterAgreesFromItsFirstAnswer) {
  TempDir dir;
  const std::string tokens = WriteTokensFile(dir);
  StatusOr<std::string> db = SharedPostgresCluster().NewDatabase();
  ASSERT_OK(db);
  auto a = EngramdProcess::Start(*db, dir.path(), {"--tokens", tokens});
  ASSERT_OK(a);
  client::Client teacher = ClientOn((*a)->port(), kTeacherToken);
  for (const std::string kind : {"box", "can", "cone", "plate"}) {
    for (uint64_t seed = 1; seed <= 4; ++seed) {
      ASSERT_OK(Teach(teacher, kind, kind, seed));
    }
  }
  ASSERT_OK(TeachSideGrasp(teacher));
  auto b = EngramdProcess::Start(*db, dir.path(), {"--tokens", tokens});
  ASSERT_OK(b);
  for (const auto deadline = Clock::now() + std::chrono::seconds(10);
       Ready((*b)->port()).first != 200 && Clock::now() < deadline;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(Ready((*b)->port()).first, 200) << Ready((*b)->port()).second;
  client::Client robot_a = ClientOn((*a)->port(), kRobotToken);
  client::Client robot_b = ClientOn((*b)->port(), kRobotToken);
  EXPECT_EQ(FixedAnswers(robot_a), FixedAnswers(robot_b));
}

// PostgreSQL stopped in immediate mode (as a crash) and started again while
// one client reads and two teach: reads never fail, teaches fail only with
// 503 and only while it is down, and every acknowledged teach is stored and
// in both replicas' answers afterwards.
TEST(ReplicationTest, ReadsGoOnAndWritesWaitWhilePostgresIsDown) {
  StatusOr<std::unique_ptr<PostgresCluster>> cluster =
      PostgresCluster::Create();
  ASSERT_OK(cluster);
  StatusOr<std::string> db = (*cluster)->NewDatabase();
  ASSERT_OK(db);
  TempDir dir;
  const std::string tokens = WriteTokensFile(dir);
  auto a = EngramdProcess::Start(*db, dir.path(), {"--tokens", tokens});
  ASSERT_OK(a);
  auto b = EngramdProcess::Start(*db, dir.path(), {"--tokens", tokens});
  ASSERT_OK(b);
  {
    client::Client teacher = ClientOn((*a)->port(), kTeacherToken);
    for (const std::string kind : {"box", "can"}) {
      for (uint64_t seed = 1; seed <= 3; ++seed) {
        ASSERT_OK(Teach(teacher, kind, kind, seed));
      }
    }
  }

  std::atomic<bool> stop{false};
  std::atomic<bool> down{false};
  std::mutex mu;
  std::vector<std::string> read_failures;
  std::vector<std::string> write_failures;
  int acknowledged[2] = {0, 0};
  int failed_while_down = 0;
  int reads = 0;
  std::vector<std::thread> clients;
  clients.emplace_back([&] {
    client::Client robot = ClientOn((*b)->port(), kRobotToken);
    for (uint64_t seed = 200; !stop; ++seed) {
      StatusOr<api::RecognizeResponse> r =
          robot.Recognize(Ask(seed % 2 ? "box" : "can", seed));
      std::lock_guard<std::mutex> lock(mu);
      ++reads;
      if (!r.ok()) read_failures.push_back(r.status().ToString());
    }
  });
  for (int w = 0; w < 2; ++w) {
    clients.emplace_back([&, w] {
      client::Client teacher =
          ClientOn((w == 0 ? *a : *b)->port(), kTeacherToken);
      const std::string category = "writer" + std::to_string(w);
      for (uint64_t seed = 1; !stop; ++seed) {
        const bool was_down = down;
        const Status s = Teach(teacher, category, "cone", seed);
        const bool is_down = down;
        std::lock_guard<std::mutex> lock(mu);
        if (s.ok()) {
          ++acknowledged[w];
        } else if ((was_down || is_down) &&
                   teacher.last_exchange().response.status == 503) {
          ++failed_while_down;
          std::this_thread::sleep_for(std::chrono::milliseconds(50));
        } else {
          write_failures.push_back(
              s.ToString() + " (HTTP " +
              std::to_string(teacher.last_exchange().response.status) + ")");
        }
      }
    });
  }
  std::this_thread::sleep_for(std::chrono::seconds(2));
  down = true;
  ASSERT_OK((*cluster)->Stop(PostgresCluster::StopMode::kImmediate));
  std::this_thread::sleep_for(std::chrono::seconds(3));
  ASSERT_OK((*cluster)->Start());
  // A write begun just before the server came back may still have met it
  // down; one second later every replica has reconnected.
  std::this_thread::sleep_for(std::chrono::seconds(1));
  down = false;
  std::this_thread::sleep_for(std::chrono::seconds(2));
  stop = true;
  for (std::thread& t : clients) t.join();

  EXPECT_THAT(read_failures, ::testing::IsEmpty());
  EXPECT_THAT(write_failures, ::testing::IsEmpty());
  EXPECT_GT(reads, 20);
  EXPECT_GT(failed_while_down, 0) << "no write met the server down";
  EXPECT_GT(acknowledged[0] + acknowledged[1], 10);

  // Every acknowledged teach is stored; a teach whose commit was cut off
  // by the crash (a 503 that said "may or may not be stored") may be too.
  client::Client admin = ClientOn((*a)->port(), kAdminToken);
  for (int w = 0; w < 2; ++w) {
    StatusOr<api::Json> detail =
        admin.GetCategory("writer" + std::to_string(w));
    ASSERT_OK(detail);
    EXPECT_GE((*detail)["views"].get<int>(), acknowledged[w]);
  }
  // Both replicas hold every stored view and answer alike.
  client::Client probe = ClientOn((*a)->port(), kTeacherToken);
  ASSERT_OK(Teach(probe, "box", "box", 99));
  client::Client robot_a = ClientOn((*a)->port(), kRobotToken);
  client::Client robot_b = ClientOn((*b)->port(), kRobotToken);
  robot_b.ReadAfter(probe.last_change());
  ASSERT_OK(robot_a.ListCategories());
  const std::string listed_a = robot_a.last_exchange().response.body;
  ASSERT_OK(robot_b.ListCategories());
  EXPECT_EQ(listed_a, robot_b.last_exchange().response.body);
  EXPECT_EQ(FixedAnswers(robot_a), FixedAnswers(robot_b));
}

}  // namespace
}  // namespace engram::testing
