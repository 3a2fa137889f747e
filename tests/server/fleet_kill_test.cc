// Eight teachers through haproxy (deploy/haproxy/fleet.cfg) to two engramd
// replicas of one PostgreSQL knowledge base, for 30 s, while one replica is
// killed with SIGKILL and started again, twice: every acknowledged teach is
// stored and in both replicas' answers afterwards, the replicas answer a
// fixed set of recognize and plan requests byte for byte alike (what each
// holds in memory, not an export read from the shared database), and the
// teachers saw HTTP errors or no answer, never a wrong answer.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <map>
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

using Clock = std::chrono::steady_clock;

constexpr int kTeachers = 8;
const char* const kKinds[] = {"box", "can", "cone", "plate"};

bool WaitReady(int port, std::chrono::seconds bound) {
  client::Client c = ClientOn(port, "");
  for (const auto deadline = Clock::now() + bound; Clock::now() < deadline;) {
    StatusOr<client::RawResponse> r = c.Send("GET", "/readyz");
    if (r.ok() && r->status == 200) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

TEST(FleetKillTest, TeachersLoseNothingWhileAReplicaIsKilledTwice) {
  TempDir dir;
  const std::string tokens = WriteTokensFile(dir);
  StatusOr<std::string> db = SharedPostgresCluster().NewDatabase();
  ASSERT_OK(db);
  // Fixed ports, so that a restarted replica is where haproxy expects it.
  const int ports[2] = {FreePort(), FreePort()};
  const auto start = [&](int i) {
    return EngramdProcess::Start(*db, dir.path(),
                                 {"--tokens", tokens, "--listen",
                                  "127.0.0.1:" + std::to_string(ports[i]),
                                  "--trusted-proxy", "127.0.0.1"});
  };
  StatusOr<std::unique_ptr<EngramdProcess>> replicas[2] = {start(0), start(1)};
  ASSERT_OK(replicas[0]);
  ASSERT_OK(replicas[1]);
  const int public_port = FreePort();
  HaproxyProcess haproxy(dir.File("haproxy.log"), public_port,
                         {ports[0], ports[1]});
  for (int port : {ports[0], ports[1]}) {
    ASSERT_TRUE(WaitReady(port, std::chrono::seconds(20)));
  }
  {
    client::Client teacher = ClientOn(public_port, kTeacherToken);
    const auto deadline = Clock::now() + std::chrono::seconds(20);
    while (!teacher.Health().ok()) {
      ASSERT_TRUE(haproxy.running()) << haproxy.Log();
      ASSERT_LT(Clock::now(), deadline) << haproxy.Log();
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    for (const char* kind : kKinds) {
      for (uint64_t seed = 1; seed <= 3; ++seed) {
        api::TeachViewRequest teach;
        teach.cloud = ToWire(SyntheticView(kind, seed));
        ASSERT_OK(teacher.TeachView(kind, teach));
      }
    }
    ASSERT_OK(TeachSideGrasp(teacher));
  }

  std::atomic<bool> stop{false};
  std::mutex mu;
  int acknowledged[kTeachers] = {};
  std::map<std::string, int> errors;  // by HTTP status (0: no answer)
  std::vector<std::string> wrong;
  std::vector<std::thread> teachers;
  for (int t = 0; t < kTeachers; ++t) {
    teachers.emplace_back([&, t] {
      client::Client teacher = ClientOn(public_port, kTeacherToken);
      const std::string category = "fleet" + std::to_string(t);
      for (uint64_t seed = 1; !stop; ++seed) {
        api::TeachViewRequest teach;
        teach.cloud = ToWire(SyntheticView(kKinds[t % 4], 1000 * t + seed));
        StatusOr<api::TeachViewResponse> r = teacher.TeachView(category, teach);
        std::lock_guard<std::mutex> lock(mu);
        if (r.ok()) {
          ++acknowledged[t];
          // An answer about another category, or one that counts fewer
          // views than were acknowledged, is a wrong answer.
          if (r->category != category ||
              r->category_views < static_cast<uint64_t>(acknowledged[t])) {
            wrong.push_back(teacher.last_exchange().response.body);
          }
        } else {
          ++errors[std::to_string(teacher.last_exchange().response.status)];
          std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
      }
    });
  }
  // Killed at 6 s and 18 s, each time started again 2 s later.
  const auto begun = Clock::now();
  for (int round = 0; round < 2; ++round) {
    std::this_thread::sleep_until(begun + std::chrono::seconds(6 + 12 * round));
    (*replicas[0])->Kill();
    std::this_thread::sleep_for(std::chrono::seconds(2));
    replicas[0] = start(0);
    ASSERT_OK(replicas[0]);
  }
  std::this_thread::sleep_until(begun + std::chrono::seconds(30));
  stop = true;
  for (std::thread& t : teachers) t.join();

  int total = 0;
  for (int t = 0; t < kTeachers; ++t) total += acknowledged[t];
  EXPECT_GT(total, 50) << "too few teaches to say anything";
  EXPECT_THAT(wrong, ::testing::IsEmpty());
  for (const auto& [status, count] : errors) {
    // No answer (0) or the proxy's or a replica's refusal, never a 4xx
    // that blames the request.
    EXPECT_TRUE(status == "0" || status == "502" || status == "503" ||
                status == "504")
        << count << " answers " << status;
  }

  ASSERT_TRUE(WaitReady(ports[0], std::chrono::seconds(20)));
  // Every acknowledged teach is stored.
  client::Client admin = ClientOn(ports[1], kAdminToken);
  for (int t = 0; t < kTeachers; ++t) {
    StatusOr<api::Json> detail = admin.GetCategory("fleet" + std::to_string(t));
    ASSERT_OK(detail);
    EXPECT_GE((*detail)["views"].get<int>(), acknowledged[t]) << t;
  }
  // Both replicas have applied the same changes (a last teach, waited
  // for on both) and answer alike from memory.
  client::Client last = ClientOn(ports[1], kTeacherToken);
  api::TeachViewRequest teach;
  teach.cloud = ToWire(SyntheticView("box", 99));
  ASSERT_OK(last.TeachView("box", teach));
  client::Client robot_a = ClientOn(ports[0], kRobotToken);
  client::Client robot_b = ClientOn(ports[1], kRobotToken);
  robot_a.ReadAfter(last.last_change());
  robot_b.ReadAfter(last.last_change());
  ASSERT_OK(robot_a.ListCategories());
  const std::string listed_a = robot_a.last_exchange().response.body;
  ASSERT_OK(robot_b.ListCategories());
  EXPECT_EQ(listed_a, robot_b.last_exchange().response.body);
  EXPECT_EQ(FixedAnswers(robot_a, 301), FixedAnswers(robot_b, 301));
  std::printf("acknowledged %d teaches; errors:", total);
  for (const auto& [status, count] : errors) {
    std::printf(" %d x HTTP %s", count, status.c_str());
  }
  std::printf("\n");
}

}  // namespace
}  // namespace engram::testing
