// What a request makes the knowledge service wait for, or makes others wait
// for: each test is named after a wait that a code read found, and counts
// what the store does (the clouds it decodes, through its decode hook) or
// orders the threads by that hook, never by timing.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <utility>

#include "perception/good.h"
#include "server/knowledge_service.h"
#include "storage/sqlite_store.h"
#include "tests/server/engramd_testing.h"
#include "tests/testing/status_matchers.h"

namespace engram::server {
namespace {

using ::engram::testing::StatusIs;
using ::engram::testing::SyntheticView;
using ::engram::testing::TempDir;

// `count` views of `category` of one small cloud, each with its GOOD (the
// service's default parameters), for storage::KnowledgeStore::Import.
void AddViews(const std::string& category, int count,
              storage::ImportBatch* batch) {
  const perception::PointCloud cloud = SyntheticView(category, 1, 60);
  const StatusOr<perception::GoodDescriptor> good =
      perception::ComputeGood(cloud, perception::GoodParams());
  KS_CHECK(good.ok()) << good.status().ToString();
  for (int i = 0; i < count; ++i) {
    storage::NewView v;
    v.category = category;
    v.cloud = cloud;
    v.descriptor = good->histogram;
    v.points_used = good->points_used;
    v.frame = "cam";
    batch->views.push_back(std::move(v));
  }
}

// GET /v1/categories/{name}/views read and decoded every view of the
// category, under the store's only mutex, to answer the newest few: with
// thousands of views, every page cost them all.
TEST(ServiceWaitsTest, CategoryViewsPageDecodesOnlyTheViewsOfThePage) {
  std::atomic<int> decoded{0};
  storage::SqliteStoreOptions options;
  options.on_cloud_decode = [&decoded](const char*, int64_t) { ++decoded; };
  auto store = storage::OpenSqliteStore(":memory:", options);
  ASSERT_OK(store);
  storage::ImportBatch batch;
  AddViews("box", 3000, &batch);
  AddViews("can", 10, &batch);
  ASSERT_OK((*store)->Import(batch, "t"));
  auto service = KnowledgeService::Open(store->get(), {});
  ASSERT_OK(service);

  const size_t points = SyntheticView("box", 1, 60).size();
  decoded = 0;
  StatusOr<ViewPage> page = (*service)->CategoryViews("box", 5, 20);
  ASSERT_OK(page);
  EXPECT_EQ(decoded.load(), 5);
  EXPECT_EQ(page->views, 3000u);
  ASSERT_EQ(page->newest.size(), 5u);
  // The newest first: the last five box views imported (ids 3000 to 2996).
  for (size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(page->newest[i].id, static_cast<int64_t>(3000 - i));
    EXPECT_EQ(page->newest[i].category, "box");
    EXPECT_EQ(page->newest[i].cloud.size(), 20u);
    EXPECT_EQ(page->newest[i].point_count, points);
  }
  decoded = 0;
  page = (*service)->CategoryViews("can", 50, 20);
  ASSERT_OK(page);
  EXPECT_EQ(decoded.load(), 10);
  EXPECT_EQ(page->views, 10u);
  EXPECT_EQ(page->newest.size(), 10u);
  EXPECT_THAT((*service)->CategoryViews("mug", 5, 20),
              StatusIs(StatusCode::kNotFound));
}

// GET /v1/export held the teach lock while it read and decoded every stored
// cloud: a teach sent meanwhile waited for the whole export. Here a teach
// is sent when the export decodes its first cloud, and must complete
// before that decode returns; the export is still of the moment it began.
TEST(ServiceWaitsTest, TeachDuringAnExportCompletesBeforeTheExportEnds) {
  TempDir dir;
  std::function<void()> at_first_decode;
  storage::SqliteStoreOptions options;
  options.synchronous = storage::Synchronous::kNormal;
  // Called on the exporting thread, which alone sets at_first_decode.
  options.on_cloud_decode = [&at_first_decode](const char*, int64_t) {
    if (at_first_decode) std::exchange(at_first_decode, nullptr)();
  };
  auto store = storage::OpenSqliteStore(dir.File("k.db"), options);
  ASSERT_OK(store);
  storage::ImportBatch batch;
  AddViews("box", 20, &batch);
  ASSERT_OK((*store)->Import(batch, "t"));
  auto service = KnowledgeService::Open(store->get(), {});
  ASSERT_OK(service);

  std::mutex mu;
  std::condition_variable cv;
  bool taught = false;
  bool taught_during_export = false;
  StatusOr<TeachViewResult> teach = InternalError("not sent");
  std::thread teacher;
  at_first_decode = [&] {
    teacher = std::thread([&] {
      StatusOr<TeachViewResult> r = (*service)->TeachView(
          "box", SyntheticView("box", 2, 60), "cam", false, "t");
      std::lock_guard<std::mutex> l(mu);
      teach = std::move(r);
      taught = true;
      cv.notify_all();
    });
    // Only a teach held up by the export misses this (generous) wait.
    std::unique_lock<std::mutex> l(mu);
    taught_during_export =
        cv.wait_for(l, std::chrono::seconds(20), [&] { return taught; });
  };
  StatusOr<KnowledgeExport> exported = (*service)->Export();
  teacher.join();
  EXPECT_TRUE(taught_during_export);
  ASSERT_OK(teach);
  ASSERT_OK(exported);
  // One point in time: the view taught meanwhile is not in the export.
  EXPECT_EQ(exported->views.size(), 20u);
  EXPECT_EQ(teach->view_id, 21);
  EXPECT_EQ((*service)->Summary().views, 21u);
  EXPECT_EQ((*store)->Counts()->views, 21u);
  // The next export has it.
  exported = (*service)->Export();
  ASSERT_OK(exported);
  EXPECT_EQ(exported->views.size(), 21u);
}

}  // namespace
}  // namespace engram::server
