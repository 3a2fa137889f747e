#include "storage/sqlite_store.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>

#include "common/random.h"
#include "migrations/migrations.h"
#include "tests/testing/status_matchers.h"
#include "tests/testing/temp_dir.h"
#include "tools/synthetic_shapes.h"

namespace engram::storage {
namespace {

using ::engram::testing::StatusIs;
using ::engram::testing::TempDir;
using ::testing::HasSubstr;

SqliteStoreOptions FixedClock() {
  SqliteStoreOptions o;
  o.clock = [] { return std::string("2019-05-20T12:00:00.000Z"); };
  return o;
}

std::unique_ptr<KnowledgeStore> OpenMemory() {
  StatusOr<std::unique_ptr<KnowledgeStore>> store =
      OpenSqliteStore(":memory:", FixedClock());
  KS_CHECK(store.ok()) << store.status().ToString();
  return *std::move(store);
}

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

TEST(MigrationsTest, NumberedFromOneWithoutGaps) {
  const auto& all = migrations::All();
  ASSERT_FALSE(all.empty());
  for (size_t i = 0; i < all.size(); ++i) {
    EXPECT_EQ(all[i].version, static_cast<int>(i) + 1) << all[i].name;
    EXPECT_FALSE(all[i].sql.empty());
  }
  EXPECT_EQ(LatestSchemaVersion(), all.back().version);
}

TEST(SqliteStoreTest, NewFileGetsEveryMigrationAndWal) {
  TempDir dir;
  const std::string path = dir.File("k.db");
  { ASSERT_OK(OpenSqliteStore(path)); }
  StatusOr<int> version = ReadSchemaVersion(path);
  ASSERT_OK(version);
  EXPECT_EQ(*version, LatestSchemaVersion());
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db, "PRAGMA journal_mode", -1, &st, nullptr);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(st, 0)),
               "wal");
  sqlite3_finalize(st);
  sqlite3_close(db);
}

TEST(SqliteStoreTest, DatabaseNewerThanBinaryIsRefusedUntouched) {
  TempDir dir;
  const std::string path = dir.File("k.db");
  { ASSERT_OK(OpenSqliteStore(path)); }
  const int newer = LatestSchemaVersion() + 1;
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  const std::string sql = "PRAGMA user_version = " + std::to_string(newer);
  ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  EXPECT_THAT(OpenSqliteStore(path),
              StatusIs(StatusCode::kFailedPrecondition,
                       HasSubstr("schema version " + std::to_string(newer))));
  EXPECT_EQ(*ReadSchemaVersion(path), newer);
}

TEST(SqliteStoreTest, FileThatIsNotADatabaseIsDataLoss) {
  TempDir dir;
  const std::string path = dir.File("junk.db");
  std::ofstream(path) << std::string(4096, 'x');
  EXPECT_THAT(OpenSqliteStore(path), StatusIs(StatusCode::kDataLoss));
}

TEST(SqliteStoreTest, AnotherProgramsDatabaseIsDataLossAndUntouched) {
  TempDir dir;
  const std::string path = dir.File("other.db");
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "CREATE TABLE notes (text TEXT)", nullptr, nullptr,
                         nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  std::ifstream before_in(path, std::ios::binary);
  const std::string before((std::istreambuf_iterator<char>(before_in)),
                           std::istreambuf_iterator<char>());
  EXPECT_THAT(OpenSqliteStore(path),
              StatusIs(StatusCode::kDataLoss,
                       HasSubstr("not an engram knowledge base")));
  std::ifstream after_in(path, std::ios::binary);
  const std::string after((std::istreambuf_iterator<char>(after_in)),
                          std::istreambuf_iterator<char>());
  EXPECT_EQ(after, before);
  EXPECT_EQ(*ReadSchemaVersion(path), 0);
}

TEST(SqliteStoreTest, ViewsRoundTripWithProvenance) {
  auto store = OpenMemory();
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

TEST(SqliteStoreTest, DeleteCategoryRemovesItsViewsAndIsAudited) {
  auto store = OpenMemory();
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

TEST(SqliteStoreTest, AffordanceAndGraspRecordsRoundTrip) {
  auto store = OpenMemory();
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

TEST(SqliteStoreTest, ImportIsAllOrNothing) {
  auto store = OpenMemory();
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

TEST(SqliteStoreTest, TokensAreReplacedByNameAndDeleted) {
  auto store = OpenMemory();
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
TEST(SqliteStoreTest, RevokedSecretIsNeverATokenAgain) {
  auto store = OpenMemory();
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

// Two processes on one file: every token change through one moves the
// generation the other reads, in the change's own transaction; a refused
// change and other knowledge leave it.
TEST(SqliteStoreTest, TokensGenerationMovesWithEveryTokenChangeOnly) {
  TempDir dir;
  const std::string path = dir.File("k.db");
  StatusOr<std::unique_ptr<KnowledgeStore>> a = OpenSqliteStore(path);
  ASSERT_OK(a);
  StatusOr<std::unique_ptr<KnowledgeStore>> b = OpenSqliteStore(path);
  ASSERT_OK(b);
  StatusOr<int64_t> start = (*b)->TokensGeneration();
  ASSERT_OK(start);
  int64_t seen = *start;
  const auto moved = [&] {
    StatusOr<int64_t> now = (*b)->TokensGeneration();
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

TEST(SqliteStoreTest, SettingsAndIntegrityAndReopen) {
  TempDir dir;
  const std::string path = dir.File("k.db");
  {
    StatusOr<std::unique_ptr<KnowledgeStore>> store = OpenSqliteStore(path);
    ASSERT_OK(store);
    EXPECT_FALSE((*(*store)->GetSetting("good.bins")).has_value());
    ASSERT_OK((*store)->PutSetting("good.bins", "15", "engramd"));
    ASSERT_OK((*store)->AddView(MakeView("mug", 1), "t"));
  }
  StatusOr<std::unique_ptr<KnowledgeStore>> store = OpenSqliteStore(path);
  ASSERT_OK(store);
  EXPECT_EQ(*(*(*store)->GetSetting("good.bins")), "15");
  EXPECT_EQ((*store)->LoadViews(true)->size(), 1u);
  EXPECT_EQ(*(*store)->IntegrityCheck(), "ok");
}

}  // namespace
}  // namespace engram::storage
