// The contract of storage/knowledge_store.h, checked against both stores
// (tests/storage/store_backends.h): what one stores the other stores alike,
// with the same errors. The SQLite store's own cases (its file, PRAGMAs)
// are in sqlite_store_test.cc, the PostgreSQL store's (its migrations, its
// server going away) in postgres_store_test.cc.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "common/random.h"
#include "tests/storage/store_backends.h"
#include "tests/testing/status_matchers.h"
#include "tools/synthetic_shapes.h"

namespace engram::storage {
namespace {

using ::engram::testing::StatusIs;
using ::testing::HasSubstr;

NewView MakeView(const std::string& category, uint64_t seed,
                 bool correction = false) {
  Rng rng(seed);
  NewView v;
  v.category = category;
  v.cloud = synthetic::SampleBox(Eigen::Vector3d(0.1, 0.05, 0.2), 300, rng);
  v.descriptor.assign(675, 0.0f);
  v.descriptor[seed % 675] = 1.0f;
  v.points_used = 300;
  v.frame = "camera";
  v.correction = correction;
  return v;
}

using StoreContractTest = StoreTest;

TEST_P(StoreContractTest, ViewsRoundTripWithProvenance) {
  auto store = Open();
  NewView v = MakeView("mug", 7, /*correction=*/true);
  v.cloud.colors.assign(v.cloud.size(), {10, 20, 30});
  StatusOr<AddViewResult> added = store->AddView(v, "teacher-ana");
  ASSERT_OK(added);
  EXPECT_TRUE(added->created_category);
  StatusOr<AddViewResult> second =
      store->AddView(MakeView("mug", 8), "robot-1");
  ASSERT_OK(second);
  EXPECT_FALSE(second->created_category);
  EXPECT_GT(second->view_id, added->view_id);

  StatusOr<std::vector<ViewRecord>> views = store->LoadViews(true);
  ASSERT_OK(views);
  ASSERT_EQ(views->size(), 2u);
  const ViewRecord& r = (*views)[0];
  EXPECT_EQ(r.id, added->view_id);
  EXPECT_EQ(r.category, "mug");
  EXPECT_EQ(r.cloud.size(), v.cloud.size());
  EXPECT_EQ(r.cloud.colors[0], (perception::Rgb{10, 20, 30}));
  EXPECT_EQ(r.descriptor, v.descriptor);
  EXPECT_EQ(r.points_used, 300u);
  EXPECT_EQ(r.frame, "camera");
  EXPECT_TRUE(r.correction);
  EXPECT_EQ(r.provenance.taught_by, "teacher-ana");
  EXPECT_EQ(r.provenance.taught_at, "2019-05-20T12:00:00.000Z");
  EXPECT_EQ((*views)[1].provenance.taught_by, "robot-1");

  StatusOr<std::vector<ViewRecord>> without = store->LoadViews(false, "mug");
  ASSERT_OK(without);
  EXPECT_TRUE((*without)[0].cloud.empty());
  EXPECT_EQ((*without)[0].point_count, v.cloud.size());
  EXPECT_TRUE(store->LoadViews(false, "cup")->empty());
}

TEST_P(StoreContractTest, DeleteCategoryRemovesItsViewsAndIsAudited) {
  auto store = Open();
  ASSERT_OK(store->AddView(MakeView("mug", 1), "t"));
  ASSERT_OK(store->AddView(MakeView("mug", 2), "t"));
  ASSERT_OK(store->AddView(MakeView("bowl", 3), "t"));
  StatusOr<size_t> removed = store->DeleteCategory("mug", "admin-bo");
  ASSERT_OK(removed);
  EXPECT_EQ(*removed, 2u);
  StatusOr<KnowledgeCounts> counts = store->Counts();
  ASSERT_OK(counts);
  EXPECT_EQ(counts->categories, 1u);
  EXPECT_EQ(counts->views, 1u);
  EXPECT_THAT(store->DeleteCategory("mug", "admin-bo"),
              StatusIs(StatusCode::kNotFound, HasSubstr("mug")));
  StatusOr<std::vector<AuditEntry>> audit = store->LoadAudit(0, 100);
  ASSERT_OK(audit);
  ASSERT_EQ(audit->size(), 4u);
  EXPECT_EQ(audit->back().action, "delete_category");
  EXPECT_EQ(audit->back().actor, "admin-bo");
  EXPECT_EQ(audit->back().subject, "mug");
  EXPECT_EQ(nlohmann::json::parse(audit->back().detail)["views_removed"], 2);
}

TEST_P(StoreContractTest, AffordanceAndGraspRecordsRoundTrip) {
  auto store = Open();
  NewAffordanceInstance a;
  a.affordance = "handle";
  a.cloud = MakeView("x", 1).cloud;
  a.table_normal = Eigen::Vector3d(0, 0.6, 0.8);
  a.descriptor = {1, 2, 3};
  a.frame = "base";
  StatusOr<int64_t> aid = store->AddAffordanceInstance(a, "t");
  ASSERT_OK(aid);
  NewGraspTemplate g;
  g.affordance = "handle";
  g.cloud = a.cloud;
  g.table_normal = a.table_normal;
  g.p_WG = Eigen::Vector3d(0.1, 0.2, 0.3);
  g.R_WG = Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY()));
  g.frame = "base";
  StatusOr<int64_t> gid = store->AddGraspTemplate(g, "t");
  ASSERT_OK(gid);

  StatusOr<std::vector<AffordanceRecord>> affs =
      store->LoadAffordanceInstances(true);
  ASSERT_OK(affs);
  ASSERT_EQ(affs->size(), 1u);
  EXPECT_EQ((*affs)[0].id, *aid);
  EXPECT_EQ((*affs)[0].table_normal, a.table_normal);
  EXPECT_EQ((*affs)[0].descriptor, a.descriptor);
  StatusOr<std::vector<GraspRecord>> grasps = store->LoadGraspTemplates(true);
  ASSERT_OK(grasps);
  ASSERT_EQ(grasps->size(), 1u);
  EXPECT_EQ((*grasps)[0].p_WG, g.p_WG);
  EXPECT_NEAR((*grasps)[0].R_WG.angularDistance(g.R_WG), 0.0, 1e-12);
  EXPECT_EQ((*grasps)[0].cloud.size(), g.cloud.size());
}

TEST_P(StoreContractTest, ImportIsAllOrNothing) {
  auto store = Open();
  ASSERT_OK(store->AddView(MakeView("mug", 1), "t"));
  ImportBatch batch;
  batch.views.push_back(MakeView("bowl", 2));
  batch.views.push_back(MakeView("plate", 3));
  batch.views.back().cloud.points[5].x() =
      std::numeric_limits<double>::infinity();
  EXPECT_THAT(store->Import(batch, "t"),
              StatusIs(StatusCode::kInvalidArgument));
  StatusOr<KnowledgeCounts> counts = store->Counts();
  ASSERT_OK(counts);
  EXPECT_EQ(counts->categories, 1u);
  EXPECT_EQ(counts->views, 1u);
  EXPECT_EQ(counts->audit_entries, 1u);

  batch.views.back() = MakeView("plate", 3);
  batch.views.back().provenance = {"site-b-teacher",
                                   "2018-01-01T00:00:00.000Z"};
  StatusOr<ImportIds> ids = store->Import(batch, "importer");
  ASSERT_OK(ids);
  EXPECT_EQ(ids->view_ids.size(), 2u);
  StatusOr<std::vector<ViewRecord>> plate = store->LoadViews(false, "plate");
  ASSERT_OK(plate);
  EXPECT_EQ((*plate)[0].provenance.taught_by, "site-b-teacher");
  EXPECT_EQ((*plate)[0].provenance.taught_at, "2018-01-01T00:00:00.000Z");
  EXPECT_EQ(store->LoadAudit(0, 10)->back().actor, "importer");
}

TEST_P(StoreContractTest, TokensAreReplacedByNameAndDeleted) {
  auto store = Open();
  ASSERT_OK(store->PutToken(
      {"robot-1", "robot", std::string(64, 'a'), "", "", {}}, "admin"));
  ASSERT_OK(store->PutToken(
      {"robot-1", "teacher", std::string(64, 'b'), "", "", {}}, "admin"));
  StatusOr<std::vector<TokenRecord>> tokens = store->LoadTokens();
  ASSERT_OK(tokens);
  ASSERT_EQ(tokens->size(), 1u);
  EXPECT_EQ((*tokens)[0].role, "teacher");
  EXPECT_EQ((*tokens)[0].token_sha256, std::string(64, 'b'));
  EXPECT_EQ((*tokens)[0].created_by, "admin");
  // Two names may not share a secret.
  EXPECT_THAT(
      store->PutToken({"robot-2", "robot", std::string(64, 'b'), "", "", {}},
                      "admin"),
      StatusIs(StatusCode::kAlreadyExists));
  // The schema refuses roles that do not exist.
  EXPECT_FALSE(
      store
          ->PutToken({"x", "superuser", std::string(64, 'c'), "", "", {}},
                     "admin")
          .ok());
  ASSERT_OK(store->DeleteToken("robot-1", "admin"));
  EXPECT_THAT(store->DeleteToken("robot-1", "admin"),
              StatusIs(StatusCode::kNotFound));
  EXPECT_TRUE(store->LoadTokens()->empty());
}

// A token deleted through the API came back at the next start, because the
// tokens file put it again: a revoked secret must never be a token again.
TEST_P(StoreContractTest, RevokedSecretIsNeverATokenAgain) {
  auto store = Open();
  const std::string a(64, 'a'), b(64, 'b'), c(64, 'c');
  ASSERT_OK(store->PutToken({"r1", "robot", a, "", "", {}}, "admin"));
  ASSERT_OK(store->DeleteToken("r1", "admin"));
  EXPECT_THAT(store->PutToken({"r1", "robot", a, "", "", {}}, "tokens-file"),
              StatusIs(StatusCode::kFailedPrecondition, HasSubstr("revoked")));
  EXPECT_THAT(store->PutToken({"other", "admin", a, "", "", {}}, "tokens-file"),
              StatusIs(StatusCode::kFailedPrecondition, HasSubstr("revoked")));
  EXPECT_TRUE(store->LoadTokens()->empty());
  // The name itself is free again, with a new secret; replacing that secret
  // revokes it too, and putting a token with its own secret revokes nothing.
  ASSERT_OK(store->PutToken({"r1", "robot", b, "", "", {}}, "admin"));
  ASSERT_OK(store->PutToken({"r1", "teacher", b, "", "", {}}, "admin"));
  ASSERT_OK(store->PutToken({"r1", "robot", c, "", "", {}}, "admin"));
  EXPECT_THAT(store->PutToken({"r2", "robot", b, "", "", {}}, "admin"),
              StatusIs(StatusCode::kFailedPrecondition));
  StatusOr<std::vector<TokenRecord>> tokens = store->LoadTokens();
  ASSERT_OK(tokens);
  ASSERT_EQ(tokens->size(), 1u);
  EXPECT_EQ((*tokens)[0].token_sha256, c);
}

// Two processes on one database: every token change through one moves the
// generation the other reads, in the change's own transaction; a refused
// change and other knowledge leave it. A SQLite file has one store at a
// time (sqlite_store_test.cc), which then reads its own changes.
TEST_P(StoreContractTest, TokensGenerationMovesWithEveryTokenChangeOnly) {
  StatusOr<std::unique_ptr<KnowledgeStore>> a = TryOpen();
  ASSERT_OK(a);
  std::unique_ptr<KnowledgeStore> other;
  if (GetParam() == Backend::kPostgres) {
    StatusOr<std::unique_ptr<KnowledgeStore>> opened = TryOpen();
    ASSERT_OK(opened);
    other = *std::move(opened);
  }
  KnowledgeStore* const b = other ? other.get() : a->get();
  StatusOr<int64_t> start = b->TokensGeneration();
  ASSERT_OK(start);
  int64_t seen = *start;
  const auto moved = [&] {
    StatusOr<int64_t> now = b->TokensGeneration();
    KS_CHECK(now.ok()) << now.status().ToString();
    const bool changed = *now != seen;
    seen = *now;
    return changed;
  };
  const std::string x(64, 'x'), y(64, 'y');
  ASSERT_OK((*a)->PutToken({"r1", "robot", x, "", "", {}}, "admin"));
  EXPECT_TRUE(moved());
  ASSERT_OK((*a)->PutToken({"r1", "robot", y, "", "", {}}, "admin"));
  EXPECT_TRUE(moved());
  EXPECT_THAT((*a)->PutToken({"r2", "robot", x, "", "", {}}, "admin"),
              StatusIs(StatusCode::kFailedPrecondition));
  EXPECT_FALSE(moved());
  ASSERT_OK((*a)->AddView(MakeView("mug", 1), "tom"));
  EXPECT_FALSE(moved());
  ASSERT_OK((*a)->DeleteToken("r1", "admin"));
  EXPECT_TRUE(moved());
  EXPECT_FALSE(moved());
}

TEST_P(StoreContractTest, SettingsAndIntegrityAndReopen) {
  {
    StatusOr<std::unique_ptr<KnowledgeStore>> store = TryOpen();
    ASSERT_OK(store);
    EXPECT_FALSE((*(*store)->GetSetting("good.bins")).has_value());
    ASSERT_OK((*store)->PutSetting("good.bins", "15", "engramd"));
    ASSERT_OK((*store)->AddView(MakeView("mug", 1), "t"));
  }
  StatusOr<std::unique_ptr<KnowledgeStore>> store = TryOpen();
  ASSERT_OK(store);
  EXPECT_EQ(*(*(*store)->GetSetting("good.bins")), "15");
  EXPECT_EQ((*store)->LoadViews(true)->size(), 1u);
  EXPECT_EQ(*(*store)->IntegrityCheck(), "ok");
}

// What a copy of the knowledge base takes along besides the knowledge
// (storage/copy_knowledge.h): every setting, and every revoked secret with
// the token that had it.
TEST_P(StoreContractTest, SettingsAndRevokedSecretsAreListed) {
  auto store = Open();
  EXPECT_TRUE(store->LoadSettings()->empty());
  EXPECT_TRUE(store->LoadRevokedTokens()->empty());
  ASSERT_OK(store->PutSetting("good.sign_rule", "third_moment", "engramd"));
  ASSERT_OK(store->PutSetting("good.bins", "15", "engramd"));
  ASSERT_OK(store->PutSetting("good.bins", "8", "engramd"));
  const std::string x(64, 'x'), y(64, 'y');
  ASSERT_OK(store->PutToken({"r1", "robot", x, "", "", {}}, "ada"));
  ASSERT_OK(store->PutToken({"r1", "robot", y, "", "", {}}, "ada"));
  StatusOr<std::vector<Setting>> settings = store->LoadSettings();
  ASSERT_OK(settings);
  ASSERT_EQ(settings->size(), 2u);
  EXPECT_EQ((*settings)[0].key, "good.bins");
  EXPECT_EQ((*settings)[0].value, "8");
  EXPECT_EQ((*settings)[1].key, "good.sign_rule");
  StatusOr<std::vector<RevokedToken>> revoked = store->LoadRevokedTokens();
  ASSERT_OK(revoked);
  ASSERT_EQ(revoked->size(), 1u);
  EXPECT_EQ((*revoked)[0].token_sha256, x);
  EXPECT_EQ((*revoked)[0].name, "r1");
  EXPECT_EQ((*revoked)[0].revoked_at, "2019-05-20T12:00:00.000Z");
  EXPECT_EQ((*revoked)[0].revoked_by, "ada");
}

// Pages of the audit log forwards (LoadAudit) and backwards
// (LoadAuditNewest, the web console's).
TEST_P(StoreContractTest, AuditIsPagedBothWays) {
  auto store = Open();
  for (int i = 0; i < 5; ++i) {
    ASSERT_OK(store->PutSetting("k" + std::to_string(i), "v", "admin"));
  }
  StatusOr<std::vector<AuditEntry>> all = store->LoadAudit(0, 100);
  ASSERT_OK(all);
  ASSERT_EQ(all->size(), 5u);
  EXPECT_EQ((*all)[0].action, "put_setting");
  EXPECT_EQ((*all)[0].subject, "k0");
  EXPECT_EQ((*all)[0].at, "2019-05-20T12:00:00.000Z");
  EXPECT_EQ(nlohmann::json::parse((*all)[0].detail)["value"], "v");
  StatusOr<std::vector<AuditEntry>> after = store->LoadAudit((*all)[1].id, 2);
  ASSERT_OK(after);
  ASSERT_EQ(after->size(), 2u);
  EXPECT_EQ((*after)[0].subject, "k2");
  EXPECT_EQ((*after)[1].subject, "k3");
  StatusOr<std::vector<AuditEntry>> newest =
      store->LoadAuditNewest(std::nullopt, 2);
  ASSERT_OK(newest);
  ASSERT_EQ(newest->size(), 2u);
  EXPECT_EQ((*newest)[0].subject, "k4");
  EXPECT_EQ((*newest)[1].subject, "k3");
  StatusOr<std::vector<AuditEntry>> before =
      store->LoadAuditNewest((*newest)[1].id, 10);
  ASSERT_OK(before);
  ASSERT_EQ(before->size(), 3u);
  EXPECT_EQ((*before)[0].subject, "k2");
  EXPECT_EQ((*before)[2].subject, "k0");
}

// A stored cloud that does not decode is DataLoss where it is read, and
// only there.
TEST_P(StoreContractTest, StoredBytesThatDoNotDecodeAreDataLoss) {
  auto store = Open();
  ASSERT_OK(store->AddView(MakeView("mug", 1), "t"));
  ExecuteSql("UPDATE views SET cloud = descriptor");
  EXPECT_THAT(store->LoadViews(true), StatusIs(StatusCode::kDataLoss));
  EXPECT_THAT(store->LoadNewestViews("mug", 1),
              StatusIs(StatusCode::kDataLoss));
  EXPECT_THAT(store->LoadContents(), StatusIs(StatusCode::kDataLoss));
  StatusOr<std::vector<ViewRecord>> without = store->LoadViews(false);
  ASSERT_OK(without);
  EXPECT_EQ(without->size(), 1u);
}

// Calls from several threads at once are serialised inside the store:
// every write lands once, with its audit row, and reads see whole rows.
TEST_P(StoreContractTest, ConcurrentCallsAreSerialised) {
  auto store = Open();
  constexpr int kThreads = 4;
  constexpr int kViews = 10;
  std::vector<std::thread> threads;
  std::vector<Status> failures(kThreads, OkStatus());
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < kViews; ++i) {
        const std::string category = "c" + std::to_string(i % 3);
        Status s =
            store->AddView(MakeView(category, 100 * t + i), "t").status();
        if (s.ok()) s = store->LoadViews(false, category).status();
        if (s.ok() && i % 5 == 0) s = store->LoadContents().status();
        if (!s.ok()) {
          failures[static_cast<size_t>(t)] = s;
          return;
        }
      }
    });
  }
  for (std::thread& t : threads) t.join();
  for (const Status& s : failures) EXPECT_OK(s);
  StatusOr<KnowledgeCounts> counts = store->Counts();
  ASSERT_OK(counts);
  EXPECT_EQ(counts->categories, 3u);
  EXPECT_EQ(counts->views, static_cast<size_t>(kThreads * kViews));
  EXPECT_EQ(counts->audit_entries, static_cast<size_t>(kThreads * kViews));
  StatusOr<std::vector<ViewRecord>> views = store->LoadViews(true);
  ASSERT_OK(views);
  ASSERT_EQ(views->size(), static_cast<size_t>(kThreads * kViews));
  for (const ViewRecord& v : *views) EXPECT_EQ(v.cloud.size(), 300u);
}

INSTANTIATE_TEST_SUITE_P(Stores, StoreContractTest,
                         ::testing::Values(Backend::kSqlite,
                                           Backend::kPostgres),
                         BackendName);

}  // namespace
}  // namespace engram::storage
