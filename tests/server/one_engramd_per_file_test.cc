// One engramd per SQLite file: each engramd keeps its learners in memory,
// so a second one on the file would silently disagree with the first. The
// second is refused at start, saying why and what serves one knowledge
// base from several engramd (PostgreSQL), and so is the engram CLI's
// local knowledge base on it; the lock goes with the process
// that held it, however it ends.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "clients/cpp/engram_client.h"
#include "tests/server/engramd_testing.h"
#include "tests/testing/engram_cli.h"
#include "tests/testing/status_matchers.h"

namespace engram::testing {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

TEST(OneEngramdPerFileTest, SecondEngramdOnTheFileExitsAtStartSayingWhy) {
  TempDir dir;
  const std::string db = dir.File("engram.db");
  const std::string tokens = WriteTokensFile(dir);
  auto first = EngramdProcess::Start(db, dir.path(), {"--tokens", tokens});
  ASSERT_OK(first);
  api::TeachViewRequest teach;
  teach.cloud = ToWire(SyntheticView("mug", 1));
  ASSERT_OK(ClientOn((*first)->port(), kTeacherToken).TeachView("mug", teach));

  auto second = EngramdProcess::Start(db, dir.path(), {"--tokens", tokens});
  ASSERT_FALSE(second.ok());
  EXPECT_THAT(
      second.status().message(),
      AllOf(HasSubstr("engramd exited early"),
            HasSubstr(db + " is in use by another engram process (pid " +
                      std::to_string((*first)->pid()) + ")"),
            HasSubstr("one engramd per SQLite file"),
            HasSubstr("use PostgreSQL (--db postgresql://")));
  // Exit code 1 (kExitFailure) is in the raw wait status as 256.
  EXPECT_THAT(second.status().message(), HasSubstr("(status 256)"));
  // So is the engram CLI on the file as a local knowledge base.
  const CliRun cli = RunCommand(BinaryDir() + "/tools/engram knowledge " +
                                "--knowledge " + db + " 2>&1");
  EXPECT_EQ(cli.exit_code, 1) << cli.out;
  EXPECT_THAT(cli.out, HasSubstr(db + " is in use by another engram process"));
  // The first goes on serving.
  EXPECT_OK(ClientOn((*first)->port(), kReaderToken).ListCategories());

  // Killed, it leaves the file to the next one at once.
  (*first)->Kill();
  auto third = EngramdProcess::Start(db, dir.path(), {"--tokens", tokens});
  ASSERT_OK(third);
  StatusOr<api::CategoryList> list =
      ClientOn((*third)->port(), kReaderToken).ListCategories();
  ASSERT_OK(list);
  EXPECT_EQ(list->total_views, 1u);
}

}  // namespace
}  // namespace engram::testing
