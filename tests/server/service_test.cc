// KnowledgeService, auth, config and metrics in process: rebuilding from the
// store, fault injection (a failed commit changes nothing), roles, tokens.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <thread>

#include "server/auth.h"
#include "server/config.h"
#include "server/knowledge_bundle.h"
#include "server/knowledge_service.h"
#include "server/metrics.h"
#include "server/wire_knowledge.h"
#include "storage/sqlite_store.h"
#include "tests/server/engramd_testing.h"
#include "tests/testing/status_matchers.h"

namespace engram::server {
namespace {

using ::engram::testing::StatusIs;
using ::engram::testing::SyntheticView;
using ::testing::HasSubstr;

// A store whose writes fail on demand; reads pass through, and loading the
// tokens runs a hook after the snapshot is read (to order a race).
class FailingStore : public storage::KnowledgeStore {
 public:
  explicit FailingStore(std::unique_ptr<storage::KnowledgeStore> inner)
      : inner_(std::move(inner)) {}
  bool fail_writes = false;
  std::function<void()> after_load_tokens;

  StatusOr<storage::AddViewResult> AddView(const storage::NewView& v,
                                           const std::string& a) override {
    if (fail_writes) return UnavailableError("disk unplugged");
    return inner_->AddView(v, a);
  }
  StatusOr<size_t> DeleteCategory(const std::string& n,
                                  const std::string& a) override {
    if (fail_writes) return UnavailableError("disk unplugged");
    return inner_->DeleteCategory(n, a);
  }
  StatusOr<int64_t> AddAffordanceInstance(
      const storage::NewAffordanceInstance& i, const std::string& a) override {
    if (fail_writes) return UnavailableError("disk unplugged");
    return inner_->AddAffordanceInstance(i, a);
  }
  StatusOr<int64_t> AddGraspTemplate(const storage::NewGraspTemplate& g,
                                     const std::string& a) override {
    if (fail_writes) return UnavailableError("disk unplugged");
    return inner_->AddGraspTemplate(g, a);
  }
  StatusOr<storage::ImportIds> Import(const storage::ImportBatch& b,
                                      const std::string& a) override {
    if (fail_writes) return UnavailableError("disk unplugged");
    return inner_->Import(b, a);
  }
  StatusOr<std::vector<storage::ViewRecord>> LoadViews(
      bool c, const std::optional<std::string>& n) const override {
    return inner_->LoadViews(c, n);
  }
  StatusOr<std::vector<storage::AffordanceRecord>> LoadAffordanceInstances(
      bool c) const override {
    return inner_->LoadAffordanceInstances(c);
  }
  StatusOr<std::vector<storage::GraspRecord>> LoadGraspTemplates(
      bool c) const override {
    return inner_->LoadGraspTemplates(c);
  }
  Status PutToken(const storage::TokenRecord& t,
                  const std::string& a) override {
    return inner_->PutToken(t, a);
  }
  Status DeleteToken(const std::string& n, const std::string& a) override {
    return inner_->DeleteToken(n, a);
  }
  StatusOr<std::vector<storage::TokenRecord>> LoadTokens() const override {
    auto tokens = inner_->LoadTokens();
    if (after_load_tokens) after_load_tokens();
    return tokens;
  }
  StatusOr<std::optional<std::string>> GetSetting(
      const std::string& k) const override {
    return inner_->GetSetting(k);
  }
  Status PutSetting(const std::string& k, const std::string& v,
                    const std::string& a) override {
    return inner_->PutSetting(k, v, a);
  }
  StatusOr<std::vector<storage::AuditEntry>> LoadAudit(
      int64_t after, size_t limit) const override {
    return inner_->LoadAudit(after, limit);
  }
  StatusOr<storage::KnowledgeCounts> Counts() const override {
    return inner_->Counts();
  }
  StatusOr<std::string> IntegrityCheck() const override {
    return inner_->IntegrityCheck();
  }
  StatusOr<storage::KnowledgeContents> LoadContents(
      const storage::ContentsOptions& o) const override {
    return inner_->LoadContents(o);
  }
  StatusOr<storage::ChangeBatch> LoadChanges(int64_t after,
                                             size_t limit) const override {
    return inner_->LoadChanges(after, limit);
  }
  StatusOr<int64_t> LastChange() const override { return inner_->LastChange(); }
  int64_t LastCommittedChange() const override {
    return inner_->LastCommittedChange();
  }

 private:
  std::unique_ptr<storage::KnowledgeStore> inner_;
};

std::unique_ptr<storage::KnowledgeStore> Memory() {
  auto s = storage::OpenSqliteStore(":memory:");
  KS_CHECK(s.ok()) << s.status().ToString();
  return *std::move(s);
}

const Eigen::Vector3d kUp = Eigen::Vector3d::UnitZ();

TEST(KnowledgeServiceTest, FailedCommitChangesNeitherStoreNorModel) {
  FailingStore store(Memory());
  auto service = KnowledgeService::Open(&store, {});
  ASSERT_OK(service);
  ASSERT_OK(
      (*service)->TeachView("box", SyntheticView("box", 1), "cam", false, "t"));
  ASSERT_OK(
      (*service)->TeachView("can", SyntheticView("can", 1), "cam", false, "t"));
  const perception::PointCloud probe = SyntheticView("mug", 9);
  auto before = (*service)->Recognize(probe, "cam", kUp, 5);
  ASSERT_OK(before);

  store.fail_writes = true;
  EXPECT_THAT((*service)->TeachView("mug", probe, "cam", false, "t"),
              StatusIs(StatusCode::kUnavailable));
  EXPECT_THAT((*service)->DeleteCategory("box", "t"),
              StatusIs(StatusCode::kUnavailable));
  EXPECT_THAT((*service)->TeachAffordance("lift", probe, "cam", kUp, "t"),
              StatusIs(StatusCode::kUnavailable));
  auto after = (*service)->Recognize(probe, "cam", kUp, 5);
  ASSERT_OK(after);
  EXPECT_EQ(api::ToJson(wire::ToWire(*after)),
            api::ToJson(wire::ToWire(*before)));
  EXPECT_EQ((*service)->Summary().views, 2u);
  EXPECT_EQ((*service)->Summary().affordance_instances, 0u);
  EXPECT_EQ(store.Counts()->views, 2u);
}

TEST(KnowledgeServiceTest, ReopeningRebuildsIdenticalAnswers) {
  testing::TempDir dir;
  const std::string path = dir.File("k.db");
  std::vector<std::string> answers;
  for (int run = 0; run < 2; ++run) {
    auto store = storage::OpenSqliteStore(path);
    ASSERT_OK(store);
    auto service = KnowledgeService::Open(store->get(), {});
    ASSERT_OK(service);
    if (run == 0) {
      for (const char* kind : {"box", "can", "mug"}) {
        for (uint64_t seed = 1; seed <= 3; ++seed) {
          ASSERT_OK((*service)->TeachView(kind, SyntheticView(kind, seed),
                                          "cam", seed == 3, "t"));
        }
        ASSERT_OK((*service)->TeachAffordance(std::string("grip_") + kind,
                                              SyntheticView(kind, 4), "cam",
                                              kUp, "t"));
      }
    }
    std::string all;
    for (const char* kind : {"box", "can", "mug"}) {
      auto r = (*service)->Recognize(SyntheticView(kind, 30), "cam", kUp, 3);
      ASSERT_OK(r);
      all += api::ToJson(wire::ToWire(*r)).dump();
    }
    all += api::ToJson(wire::ToWire((*service)->ListCategories())).dump();
    answers.push_back(all);
  }
  EXPECT_EQ(answers[0], answers[1]);
}

// A grasp template was built from the taught cloud's doubles and rebuilt at
// the next start from the stored float32 cloud: a template accepted at
// teach time could be rejected then (and engramd refuse to start), and the
// plans it gave changed. The sampled coordinates have more digits than
// float32 keeps.
TEST(KnowledgeServiceTest, GraspTemplateIsRebuiltAtStartAsItWasAccepted) {
  testing::TempDir dir;
  const std::string path = dir.File("k.db");
  const perception::PointCloud taught = testing::GraspObject();
  const perception::PointCloud probe = testing::GraspObject(/*seed=*/22);
  std::vector<std::string> plans;
  for (int run = 0; run < 2; ++run) {
    auto store = storage::OpenSqliteStore(path);
    ASSERT_OK(store);
    auto service = KnowledgeService::Open(store->get(), {});
    ASSERT_OK(service);
    if (run == 0) {
      ASSERT_OK(
          (*service)->TeachAffordance("side_grasp", taught, "cam", kUp, "t"));
      ASSERT_OK((*service)->TeachGrasp("side_grasp", taught, "cam", kUp,
                                       testing::SideGrasp(), "t"));
    }
    auto plan =
        (*service)->PlanGrasp(probe, "cam", kUp, "side_grasp", std::nullopt);
    ASSERT_OK(plan);
    ASSERT_TRUE(plan->found) << plan->reason;
    plans.push_back(api::ToJson(wire::ToWire(*plan)).dump());
  }
  EXPECT_EQ(plans[0], plans[1]);
}

TEST(KnowledgeServiceTest, StoredGoodParametersWinOverConfiguredOnes) {
  testing::TempDir dir;
  const std::string path = dir.File("k.db");
  ServiceOptions eight;
  eight.good.bins = 8;
  {
    auto store = storage::OpenSqliteStore(path);
    ASSERT_OK(store);
    ASSERT_OK(KnowledgeService::Open(store->get(), eight));
  }
  auto store = storage::OpenSqliteStore(path);
  ASSERT_OK(store);
  auto service = KnowledgeService::Open(store->get(), {});
  ASSERT_OK(service);
  EXPECT_EQ(wire::ParametersJson((*service)->options())["good"]["bins"], 8);
  EXPECT_EQ(wire::ParametersJson((*service)->options())["good"]["length"], 192);
}

// The settings that shape answers live in the knowledge base: a later
// start takes them, and one that chose another value is refused naming the
// setting, so that two replicas of one database cannot answer differently.
TEST(KnowledgeServiceTest,
     ChosenSettingsThatDisagreeWithTheStoredOnesAreRefused) {
  testing::TempDir dir;
  const std::string path = dir.File("k.db");
  ServiceOptions normalized;
  normalized.category.count_mode = models::CountMode::kNormalized;
  normalized.chosen = {"count-mode"};
  {
    auto store = storage::OpenSqliteStore(path);
    ASSERT_OK(store);
    ASSERT_OK(KnowledgeService::Open(store->get(), normalized));
  }
  auto store = storage::OpenSqliteStore(path);
  ASSERT_OK(store);
  auto service = KnowledgeService::Open(store->get(), {});
  ASSERT_OK(service);
  EXPECT_EQ((*service)->options().category.count_mode,
            models::CountMode::kNormalized);
  ServiceOptions other;
  other.chosen = {"count-mode"};
  EXPECT_THAT(
      KnowledgeService::Open(store->get(), other),
      StatusIs(StatusCode::kFailedPrecondition,
               ::testing::AllOf(HasSubstr("category.count_mode"),
                                HasSubstr("'normalized'"),
                                HasSubstr("--count-mode says 'scaled_mass'"))));
  ServiceOptions bins;
  bins.good.bins = 9;
  bins.chosen = {"bins"};
  EXPECT_THAT(KnowledgeService::Open(store->get(), bins),
              StatusIs(StatusCode::kFailedPrecondition,
                       HasSubstr("setting good.bins")));
  // The same value chosen again is no disagreement.
  EXPECT_OK(KnowledgeService::Open(store->get(), normalized));
}

TEST(KnowledgeServiceTest, KnowledgeBaseFromBeforeTheSignFixKeepsItsRule) {
  testing::TempDir dir;
  const std::string path = dir.File("k.db");
  {
    // What an older engramd wrote: the rule's name but no rule version.
    auto store = storage::OpenSqliteStore(path);
    ASSERT_OK(store);
    ASSERT_OK((*store)->PutSetting("good.bins", "15", "test"));
    ASSERT_OK((*store)->PutSetting("good.sign_rule", "third_moment", "test"));
  }
  for (int run = 0; run < 2; ++run) {
    auto store = storage::OpenSqliteStore(path);
    ASSERT_OK(store);
    auto service = KnowledgeService::Open(store->get(), {});
    ASSERT_OK(service);
    EXPECT_EQ(wire::ParametersJson((*service)->options())["good"]["sign_rule"],
              "third_moment_x");
  }
  // A new knowledge base gets today's rule, and keeps it.
  const std::string fresh = dir.File("fresh.db");
  for (int run = 0; run < 2; ++run) {
    auto store = storage::OpenSqliteStore(fresh);
    ASSERT_OK(store);
    auto service = KnowledgeService::Open(store->get(), {});
    ASSERT_OK(service);
    EXPECT_EQ(wire::ParametersJson((*service)->options())["good"]["sign_rule"],
              "third_moment");
  }
}

TEST(KnowledgeServiceTest, DeleteAndNotFound) {
  auto store = Memory();
  auto service = KnowledgeService::Open(store.get(), {});
  ASSERT_OK(service);
  ASSERT_OK(
      (*service)->TeachView("box", SyntheticView("box", 1), "cam", true, "t"));
  EXPECT_THAT((*service)->GetCategory("can"), StatusIs(StatusCode::kNotFound));
  EXPECT_THAT((*service)->DeleteCategory("can", "admin"),
              StatusIs(StatusCode::kNotFound));
  auto removed = (*service)->DeleteCategory("box", "admin");
  ASSERT_OK(removed);
  EXPECT_EQ(removed->views_removed, 1u);
  EXPECT_EQ((*service)->Summary().views, 0u);
  EXPECT_EQ((*service)->Summary().corrections, 0u);
  auto r = (*service)->Recognize(SyntheticView("box", 2), "cam", kUp, 5);
  ASSERT_OK(r);
  EXPECT_FALSE(r->category.has_value());
}

// An import goes through the wire layer's decoder, which hands each entry
// to the service as it decodes it: the bundle is refused at its first bad
// entry (here a view whose points coincide, before an instance with an
// unknown field), naming it, and nothing is imported; a good bundle is
// imported whole.
TEST(KnowledgeServiceTest, ImportRefusedAtItsFirstBadEntryChangesNothing) {
  auto from_store = Memory();
  auto from = KnowledgeService::Open(from_store.get(), {});
  ASSERT_OK(from);
  ASSERT_OK(
      (*from)->TeachView("box", SyntheticView("box", 1), "cam", false, "t"));
  ASSERT_OK((*from)->TeachAffordance("lift", SyntheticView("box", 2), "cam",
                                     kUp, "t"));
  StatusOr<KnowledgeExport> exported = (*from)->Export();
  ASSERT_OK(exported);
  const api::Json good = wire::EncodeBundle(*exported);

  auto store = Memory();
  auto service = KnowledgeService::Open(store.get(), {});
  ASSERT_OK(service);
  api::Json bad = good;
  api::Json flat = bad["views"][0];
  flat["cloud"] = {
      {"points", {{0.1, 0.1, 0.1}, {0.1, 0.1, 0.1}, {0.1, 0.1, 0.1}}}};
  bad["views"].push_back(flat);
  bad["affordance_instances"][0]["colour"] = "red";
  EXPECT_THAT(
      wire::DecodeBundle(bad, (*service)->limits(), **service).status(),
      StatusIs(StatusCode::kInvalidArgument, HasSubstr("/views/1/cloud: ")));
  EXPECT_EQ((*service)->Summary().views, 0u);

  StatusOr<PendingImport> in =
      wire::DecodeBundle(good, (*service)->limits(), **service);
  ASSERT_OK(in);
  EXPECT_EQ(in->views(), 1u);
  EXPECT_EQ(in->affordance_instances(), 1u);
  StatusOr<ImportCounts> added = (*service)->CommitImport(*std::move(in), "t");
  ASSERT_OK(added);
  EXPECT_EQ(added->views, 1u);
  EXPECT_EQ(added->new_categories, 1u);
  EXPECT_EQ(added->affordance_instances, 1u);
  EXPECT_EQ((*service)->Summary().views, 1u);
  const perception::PointCloud probe = SyntheticView("box", 9);
  auto there = (*from)->Recognize(probe, "cam", kUp, 5);
  auto here = (*service)->Recognize(probe, "cam", kUp, 5);
  ASSERT_OK(there);
  ASSERT_OK(here);
  EXPECT_EQ(api::ToJson(wire::ToWire(*here)),
            api::ToJson(wire::ToWire(*there)));
}

TEST(AuthTest, Sha256KnownVectors) {
  EXPECT_EQ(Sha256Hex(""),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(AuthTest, RolesAllowWhatTheyShould) {
  for (bool robots_teach : {false, true}) {
    EXPECT_TRUE(Allows(Role::kReader, Permission::kAsk, robots_teach));
    EXPECT_FALSE(Allows(Role::kReader, Permission::kPlan, robots_teach));
    EXPECT_FALSE(Allows(Role::kReader, Permission::kTeach, robots_teach));
    EXPECT_TRUE(Allows(Role::kRobot, Permission::kPlan, robots_teach));
    EXPECT_EQ(Allows(Role::kRobot, Permission::kTeach, robots_teach),
              robots_teach);
    EXPECT_FALSE(Allows(Role::kRobot, Permission::kTransfer, robots_teach));
    EXPECT_TRUE(Allows(Role::kTeacher, Permission::kTeach, robots_teach));
    EXPECT_TRUE(Allows(Role::kTeacher, Permission::kTransfer, robots_teach));
    EXPECT_FALSE(Allows(Role::kTeacher, Permission::kAdmin, robots_teach));
    EXPECT_TRUE(Allows(Role::kAdmin, Permission::kAdmin, robots_teach));
  }
}

TEST(AuthTest, TokensFileIsCheckedLineByLine) {
  auto ok = ParseTokensFile(
      "# comment\n\nada admin 0123456789abcdef  # trailing\nr2 robot "
      "fedcba9876543210\n");
  ASSERT_OK(ok);
  ASSERT_EQ(ok->size(), 2u);
  EXPECT_EQ((*ok)[1].role, Role::kRobot);
  EXPECT_THAT(ParseTokensFile("ada admin short\n"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("line 1")));
  EXPECT_THAT(ParseTokensFile("ada root 0123456789abcdef\n"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("role")));
  EXPECT_THAT(
      ParseTokensFile("a admin 0123456789abcdef\nb admin 0123456789abcdef\n"),
      StatusIs(StatusCode::kInvalidArgument, HasSubstr("line 2")));
  EXPECT_THAT(ParseTokensFile("a admin\n"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("NAME ROLE")));
}

TEST(AuthTest, RegistryKeepsOnlyHashes) {
  auto store = Memory();
  auto registry = TokenRegistry::Load(store.get());
  ASSERT_OK(registry);
  auto secret = (*registry)->Issue("r2", Role::kRobot, "ada");
  ASSERT_OK(secret);
  EXPECT_THAT(*secret, HasSubstr("egt_"));
  auto who = (*registry)->Authenticate(*secret);
  ASSERT_OK(who);
  EXPECT_EQ(who->name, "r2");
  EXPECT_EQ(who->role, Role::kRobot);
  EXPECT_THAT((*registry)->Authenticate("guess"),
              StatusIs(StatusCode::kUnauthenticated));
  auto stored = store->LoadTokens();
  ASSERT_OK(stored);
  EXPECT_EQ((*stored)[0].token_sha256, Sha256Hex(*secret));
  EXPECT_EQ((*stored)[0].token_sha256.find(*secret), std::string::npos);
  ASSERT_OK((*registry)->Remove("r2", "ada"));
  EXPECT_THAT((*registry)->Authenticate(*secret),
              StatusIs(StatusCode::kUnauthenticated));
  auto audit = store->LoadAudit(0, 10);
  ASSERT_OK(audit);
  EXPECT_EQ(audit->back().actor, "ada");
}

// A token deleted while another was created came back to life: the
// creation reloaded a snapshot read before the deletion committed, and
// installed it after the deletion's.
TEST(AuthTest, TokenDeletedWhileAnotherIsCreatedStaysDeleted) {
  FailingStore store(Memory());
  auto registry = TokenRegistry::Load(&store);
  ASSERT_OK(registry);
  auto victim = (*registry)->Issue("victim", Role::kRobot, "ada");
  ASSERT_OK(victim);
  std::thread deleter;
  std::atomic<bool> armed{true};
  store.after_load_tokens = [&] {
    if (!armed.exchange(false)) return;
    // The creation has read its snapshot; the deletion runs now.
    deleter =
        std::thread([&] { EXPECT_OK((*registry)->Remove("victim", "ada")); });
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  };
  auto other = (*registry)->Issue("other", Role::kRobot, "ada");
  ASSERT_OK(other);
  deleter.join();
  EXPECT_THAT((*registry)->Authenticate(*victim),
              StatusIs(StatusCode::kUnauthenticated));
  EXPECT_OK((*registry)->Authenticate(*other));
  EXPECT_EQ((*registry)->size(), 1u);
}

TEST(AuthTest, TokensFileNamesTheRobotsATokenActsAs) {
  auto file = ParseTokensFile(
      "cam robot cam-secret-0123456789 r1,r2\n"
      "any robot any-secret-0123456789\n");
  ASSERT_OK(file);
  EXPECT_THAT((*file)[0].robots, ::testing::ElementsAre("r1", "r2"));
  EXPECT_TRUE((*file)[1].robots.empty());
  EXPECT_THAT(ParseTokensFile("cam robot cam-secret-0123456789 r1,,r2\n"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("line 1")));
  EXPECT_THAT(ParseTokensFile("cam robot cam-secret-0123456789 r1 extra\n"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("[ROBOTS]")));
  auto store = Memory();
  auto registry = TokenRegistry::Load(store.get());
  ASSERT_OK(registry);
  ASSERT_OK((*registry)->AddFromFile(*file, "tokens-file"));
  auto cam = (*registry)->Authenticate("cam-secret-0123456789");
  ASSERT_OK(cam);
  EXPECT_OK(MayActAs(*cam, "r2"));
  EXPECT_THAT(MayActAs(*cam, "r3"),
              StatusIs(StatusCode::kPermissionDenied,
                       HasSubstr("may act as r1, r2, not as robot 'r3'")));
  auto any = (*registry)->Authenticate("any-secret-0123456789");
  ASSERT_OK(any);
  EXPECT_OK(MayActAs(*any, "r3"));
  // The binding survives a reload from the store.
  auto again = TokenRegistry::Load(store.get());
  ASSERT_OK(again);
  EXPECT_THAT(MayActAs(*(*again)->Authenticate("cam-secret-0123456789"), "r3"),
              StatusIs(StatusCode::kPermissionDenied));
}

TEST(AuthTest, TokensFileAddsOnlyTokensTheDatabaseNeverSaw) {
  auto store = Memory();
  auto registry = TokenRegistry::Load(store.get());
  ASSERT_OK(registry);
  auto file = ParseTokensFile(
      "ada admin admin-secret-0123456789\n"
      "r2 robot robot-secret-0123456789\n");
  ASSERT_OK(file);
  auto first = (*registry)->AddFromFile(*file, "tokens-file");
  ASSERT_OK(first);
  EXPECT_THAT(first->added, ::testing::ElementsAre("ada", "r2"));
  ASSERT_OK((*registry)->Remove("r2", "ada"));
  // The next start reads the same file, with one secret changed.
  auto again = ParseTokensFile(
      "ada admin changed-secret-0123456789\n"
      "r2 robot robot-secret-0123456789\n"
      "tom teacher teacher-secret-0123456789\n");
  ASSERT_OK(again);
  auto second = (*registry)->AddFromFile(*again, "tokens-file");
  ASSERT_OK(second);
  EXPECT_THAT(second->added, ::testing::ElementsAre("tom"));
  EXPECT_THAT(second->kept, ::testing::ElementsAre("ada"));
  EXPECT_THAT(second->revoked, ::testing::ElementsAre("r2"));
  EXPECT_THAT((*registry)->Authenticate("robot-secret-0123456789"),
              StatusIs(StatusCode::kUnauthenticated));
  EXPECT_OK((*registry)->Authenticate("admin-secret-0123456789"));
  EXPECT_THAT((*registry)->Authenticate("changed-secret-0123456789"),
              StatusIs(StatusCode::kUnauthenticated));
}

TEST(ConfigTest, DefaultsAndNoAuthOnlyOnLoopback) {
  auto c = ParseServerFlags({});
  ASSERT_OK(c);
  EXPECT_EQ(c->db_path, "var/engram.db");
  EXPECT_EQ(c->host, "127.0.0.1");
  EXPECT_EQ(c->port, 8080);
  EXPECT_EQ(c->synchronous, storage::Synchronous::kFull);
  EXPECT_OK(ParseServerFlags({"--no-auth", "--listen", "127.0.0.2:9000"}));
  EXPECT_OK(ParseServerFlags({"--no-auth", "--listen", "[::1]:9000"}));
  EXPECT_THAT(ParseServerFlags({"--no-auth", "--listen", "0.0.0.0:8080"}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("--no-auth")));
  EXPECT_THAT(ParseServerFlags({"--no-auth", "--listen", "192.168.1.5:80"}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("loopback")));
  EXPECT_THAT(ParseServerFlags({"--listen", "8080"}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("--listen")));
  EXPECT_THAT(
      ParseServerFlags({"--synchronous", "sometimes"}),
      StatusIs(StatusCode::kInvalidArgument, HasSubstr("--synchronous")));
  EXPECT_THAT(ParseServerFlags({"--thread", "4"}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("thread")));
  EXPECT_TRUE(IsLoopback("localhost"));
  EXPECT_FALSE(IsLoopback("10.0.0.1"));
}

TEST(ConfigTest, ModelFlagsAndTheirDefaults) {
  auto c = ParseServerFlags({});
  ASSERT_OK(c);
  EXPECT_EQ(c->service.category.count_mode, models::CountMode::kScaledMass);
  EXPECT_EQ(c->service.category.scaled_mass, 3000.0);
  EXPECT_EQ(c->service.affordance.unknown_rule,
            models::UnknownRule::kRelativeToSpread);
  auto fixed = ParseServerFlags({"--unknown-threshold", "0.3"});
  ASSERT_OK(fixed);
  EXPECT_EQ(fixed->service.affordance.unknown_rule,
            models::UnknownRule::kAbsolute);
  EXPECT_EQ(fixed->service.affordance.unknown_threshold, 0.3);
  auto relative = ParseServerFlags({"--relative-threshold", "1.5"});
  ASSERT_OK(relative);
  EXPECT_EQ(relative->service.affordance.unknown_rule,
            models::UnknownRule::kRelativeToSpread);
  EXPECT_EQ(relative->service.affordance.relative_threshold, 1.5);
  EXPECT_THAT(ParseServerFlags(
                  {"--unknown-threshold", "0.3", "--relative-threshold", "1"}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("one of")));
  EXPECT_THAT(ParseServerFlags({"--scaled-mass", "-1"}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("scaled-mass")));
  EXPECT_THAT(ParseServerFlags({"--relative-threshold", "0"}),
              StatusIs(StatusCode::kInvalidArgument,
                       HasSubstr("--relative-threshold")));
}

TEST(MetricsTest, PrometheusTextWithHistogramsAndCounts) {
  Metrics m;
  m.Record("POST", "/v1/recognize", 200, "", 0.0007);
  m.Record("POST", "/v1/recognize", 400, "INVALID_ARGUMENT", 0.003);
  KnowledgeSummary k;
  k.categories = 3;
  k.views = 10;
  const std::string text = m.Render(k, 4, 12.5);
  EXPECT_THAT(text, HasSubstr("engram_http_requests_total{method=\"POST\","
                              "route=\"/v1/recognize\",status=\"200\"} 1"));
  EXPECT_THAT(text, HasSubstr("engram_http_request_duration_seconds_bucket{"
                              "method=\"POST\",route=\"/v1/recognize\",le="
                              "\"0.001\"} 1"));
  EXPECT_THAT(text, HasSubstr("le=\"+Inf\"} 2"));
  EXPECT_THAT(text, HasSubstr("engram_http_errors_total{code="
                              "\"INVALID_ARGUMENT\"} 1"));
  EXPECT_THAT(text, HasSubstr("engram_knowledge_views 10"));
  EXPECT_THAT(text, HasSubstr("# TYPE engram_knowledge_categories gauge"));
}

}  // namespace
}  // namespace engram::server
