// The stores' reads that others must not wait for, checked against both
// (tests/storage/store_backends.h): a page of a category's views decodes
// only the page, and LoadContents reads one point in time while writes go
// on. Decodes are counted through the stores' on_cloud_decode option.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "storage/sqlite_store.h"
#include "tests/storage/store_backends.h"
#include "tests/testing/status_matchers.h"
#include "tests/testing/temp_dir.h"

namespace engram::storage {
namespace {

NewView View(const std::string& category, int points) {
  NewView v;
  v.category = category;
  for (int i = 0; i < points; ++i) {
    v.cloud.points.emplace_back(0.01 * i, 0.02, 0.5);
  }
  v.descriptor = {1.0f, 2.0f};
  v.points_used = static_cast<size_t>(points);
  v.frame = "cam";
  return v;
}

using StoreReadsTest = StoreTest;

TEST_P(StoreReadsTest, NewestViewsAreOnePageOfOneCategoryNewestFirst) {
  std::vector<std::string> decoded;
  StoreHooks hooks;
  hooks.on_cloud_decode = [&decoded](const char* table, int64_t id) {
    decoded.push_back(std::string(table) + "/" + std::to_string(id));
  };
  auto store = TryOpen(hooks);
  ASSERT_OK(store);
  // Ids 1..8: a, b, a, b, ...
  for (int i = 0; i < 8; ++i) {
    ASSERT_OK((*store)->AddView(View(i % 2 == 0 ? "a" : "b", 3 + i), "t"));
  }
  StatusOr<NewestViews> page = (*store)->LoadNewestViews("a", 3);
  ASSERT_OK(page);
  EXPECT_EQ(page->total, 4u);
  ASSERT_EQ(page->views.size(), 3u);
  EXPECT_EQ(page->views[0].id, 7);
  EXPECT_EQ(page->views[1].id, 5);
  EXPECT_EQ(page->views[2].id, 3);
  EXPECT_EQ(page->views[0].cloud.size(), 9u);
  EXPECT_EQ(page->views[0].point_count, 9u);
  EXPECT_EQ(page->views[0].descriptor, (std::vector<float>{1.0f, 2.0f}));
  EXPECT_EQ(decoded,
            (std::vector<std::string>{"views/7", "views/5", "views/3"}));
  page = (*store)->LoadNewestViews("b", 10);
  ASSERT_OK(page);
  EXPECT_EQ(page->total, 4u);
  EXPECT_EQ(page->views.size(), 4u);
  page = (*store)->LoadNewestViews("c", 10);
  ASSERT_OK(page);
  EXPECT_EQ(page->total, 0u);
  EXPECT_TRUE(page->views.empty());
}

TEST_P(StoreReadsTest, ContentsAreOnePointInTimeWhileTheStoreWrites) {
  KnowledgeStore* writer = nullptr;
  std::function<void()> at_first_decode;
  StoreHooks hooks;
  hooks.on_cloud_decode = [&at_first_decode](const char*, int64_t) {
    if (at_first_decode) std::exchange(at_first_decode, nullptr)();
  };
  auto store = TryOpen(hooks);
  ASSERT_OK(store);
  writer = store->get();
  for (int i = 0; i < 5; ++i) ASSERT_OK(writer->AddView(View("a", 4), "t"));
  NewAffordanceInstance lift;
  lift.affordance = "lift";
  lift.cloud = View("a", 4).cloud;
  lift.descriptor = {3.0f};
  ASSERT_OK(writer->AddAffordanceInstance(lift, "t"));
  // Writes committed while the contents are read: not in them, and not
  // held up (on this very thread, so that a held lock would deadlock).
  Status during = InternalError("not run");
  at_first_decode = [&] {
    during = writer->AddView(View("b", 4), "t").status();
    if (during.ok()) during = writer->AddAffordanceInstance(lift, "t").status();
  };
  StatusOr<KnowledgeContents> contents = writer->LoadContents();
  ASSERT_OK(during);
  ASSERT_OK(contents);
  EXPECT_EQ(contents->views.size(), 5u);
  EXPECT_EQ(contents->affordance_instances.size(), 1u);
  EXPECT_TRUE(contents->grasp_templates.empty());
  EXPECT_EQ(contents->views[4].cloud.size(), 4u);
  EXPECT_EQ(contents->affordance_instances[0].cloud.size(), 4u);
  StatusOr<KnowledgeCounts> counts = writer->Counts();
  ASSERT_OK(counts);
  EXPECT_EQ(counts->views, 6u);
  EXPECT_EQ(counts->affordance_instances, 2u);
  contents = writer->LoadContents();
  ASSERT_OK(contents);
  EXPECT_EQ(contents->views.size(), 6u);
  EXPECT_EQ(contents->affordance_instances.size(), 2u);
}

INSTANTIATE_TEST_SUITE_P(Stores, StoreReadsTest,
                         ::testing::Values(Backend::kSqlite,
                                           Backend::kPostgres),
                         BackendName);

TEST(SqliteReadsTest, ContentsOfAnInMemoryStoreAreAllOfIt) {
  auto store = OpenSqliteStore(":memory:");
  ASSERT_OK(store);
  for (int i = 0; i < 3; ++i) ASSERT_OK((*store)->AddView(View("a", 4), "t"));
  StatusOr<KnowledgeContents> contents = (*store)->LoadContents();
  ASSERT_OK(contents);
  ASSERT_EQ(contents->views.size(), 3u);
  EXPECT_EQ(contents->views[0].id, 1);
  EXPECT_EQ(contents->views[2].cloud.size(), 4u);
}

}  // namespace
}  // namespace engram::storage
