// Durability: a client teaches 500 views in a burst while engramd is killed
// with SIGKILL at a seeded random moment. After a restart every view whose
// teach was answered 2xx is there, and PRAGMA integrity_check says "ok".
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <atomic>
#include <set>
#include <thread>

#include "clients/cpp/engram_client.h"
#include "tests/server/engramd_testing.h"
#include "tests/testing/status_matchers.h"

namespace engram::testing {
namespace {

std::string IntegrityCheck(const std::string& path) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) !=
      SQLITE_OK) {
    sqlite3_close(db);
    return "cannot open";
  }
  sqlite3_stmt* st = nullptr;
  std::string out;
  sqlite3_prepare_v2(db, "PRAGMA integrity_check", -1, &st, nullptr);
  while (sqlite3_step(st) == SQLITE_ROW) {
    out += reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  return out;
}

TEST(DurabilityTest, EveryAcknowledgedTeachSurvivesSigkill) {
  constexpr int kBurst = 500;
  TempDir dir;
  const std::string db = dir.File("engram.db");
  const std::string tokens = WriteTokensFile(dir);
  StatusOr<std::unique_ptr<EngramdProcess>> server =
      EngramdProcess::Start(db, dir.path(), {"--tokens", tokens});
  ASSERT_OK(server);

  // Small views keep the burst short; the seeded moment is "after k
  // acknowledged teaches", k drawn in [50, 450), so the kill always lands
  // inside the burst whatever the disk's speed.
  std::vector<api::TeachViewRequest> requests(kBurst);
  for (int i = 0; i < kBurst; ++i) {
    requests[static_cast<size_t>(i)].cloud = ToWire(SyntheticView(
        i % 2 ? "can" : "box", 1000 + static_cast<uint64_t>(i), 150));
  }
  Rng rng(20190520);
  const int kill_after = 50 + static_cast<int>(rng.Below(400));

  std::atomic<int> acknowledged{0};
  std::vector<int64_t> acked_ids;
  std::vector<std::string> acked_categories;
  int failures_after_kill = 0;
  std::thread teacher([&] {
    client::ClientOptions o;
    o.port = (*server)->port();
    o.token = kTeacherToken;
    o.timeout_ms = 5000;
    client::Client c(o);
    for (int i = 0; i < kBurst; ++i) {
      const std::string category = i % 2 ? "can" : "box";
      StatusOr<api::TeachViewResponse> r =
          c.TeachView(category, requests[static_cast<size_t>(i)]);
      if (!r.ok()) {
        ++failures_after_kill;
        if (failures_after_kill > 3) break;
        continue;
      }
      acked_ids.push_back(r->view_id);
      acked_categories.push_back(category);
      acknowledged.fetch_add(1);
    }
  });
  while (acknowledged.load() < kill_after) {
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  (*server)->Kill();
  teacher.join();
  ASSERT_GE(static_cast<int>(acked_ids.size()), kill_after);
  EXPECT_LT(static_cast<int>(acked_ids.size()), kBurst)
      << "the kill landed after the burst";

  EXPECT_EQ(IntegrityCheck(db), "ok");
  StatusOr<std::unique_ptr<EngramdProcess>> again =
      EngramdProcess::Start(db, dir.path(), {"--tokens", tokens});
  ASSERT_OK(again);
  client::ClientOptions o;
  o.port = (*again)->port();
  o.token = kReaderToken;
  client::Client reader(o);
  std::set<int64_t> stored;
  for (const std::string category : {"box", "can"}) {
    StatusOr<api::Json> c = reader.GetCategory(category);
    ASSERT_OK(c);
    for (const api::Json& v : (*c)["view_list"])
      stored.insert(v["id"].get<int64_t>());
  }
  for (int64_t id : acked_ids) {
    EXPECT_TRUE(stored.count(id)) << "acknowledged view " << id << " lost";
  }
  // At most the one teach in flight at the kill may be there unacknowledged.
  EXPECT_LE(stored.size(), acked_ids.size() + 1);
  StatusOr<api::CategoryList> list = reader.ListCategories();
  ASSERT_OK(list);
  EXPECT_EQ(list->total_views, stored.size());
  EXPECT_EQ((*again)->Terminate(), 0);
  EXPECT_EQ(IntegrityCheck(db), "ok");
}

}  // namespace
}  // namespace engram::testing
