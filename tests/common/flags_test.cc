#include "common/flags.h"

#include <gtest/gtest.h>

#include "tests/testing/status_matchers.h"

namespace engram {
namespace {

using ::engram::testing::StatusIs;

TEST(FlagsTest, ParsesValuesBoolsAndPositionals) {
  auto f = Flags::Parse(
      {"a.pcd", "--bins", "8", "--table-normal=0,0,1", "--json", "b.pcd"},
      {"bins", "table-normal"}, {"json"});
  ASSERT_OK(f);
  EXPECT_EQ(f->positional(), (std::vector<std::string>{"a.pcd", "b.pcd"}));
  EXPECT_EQ(*f->GetInt("bins", 15), 8);
  EXPECT_TRUE(f->Has("json"));
  auto v = f->GetDoubles("table-normal", 3);
  ASSERT_OK(v);
  EXPECT_EQ((*v)[2], 1.0);
}

TEST(FlagsTest, RejectsUnknownAndMissingValues) {
  EXPECT_THAT(
      Flags::Parse({"--bogus"}, {"bins"}),
      StatusIs(StatusCode::kInvalidArgument, ::testing::HasSubstr("--bogus")));
  EXPECT_THAT(Flags::Parse({"--bins"}, {"bins"}),
              StatusIs(StatusCode::kInvalidArgument,
                       ::testing::HasSubstr("needs a value")));
}

TEST(FlagsTest, SplitsCommaListsDroppingEmptyItems) {
  EXPECT_EQ(SplitCommaList("good:15,esf,vfh"),
            (std::vector<std::string>{"good:15", "esf", "vfh"}));
  EXPECT_EQ(SplitCommaList(",a,,b,"), (std::vector<std::string>{"a", "b"}));
  EXPECT_TRUE(SplitCommaList("").empty());
  EXPECT_TRUE(SplitCommaList(",,").empty());
}

TEST(FlagsTest, RejectsBadNumbers) {
  auto f = Flags::Parse({"--bins", "8x", "--n", "1,nan,2"}, {"bins", "n"});
  ASSERT_OK(f);
  EXPECT_THAT(f->GetInt("bins", 1), StatusIs(StatusCode::kInvalidArgument,
                                             ::testing::HasSubstr("--bins")));
  EXPECT_THAT(f->GetDoubles("n", 3), StatusIs(StatusCode::kInvalidArgument));
  EXPECT_THAT(f->GetDoubles("bins", 3), StatusIs(StatusCode::kInvalidArgument));
}

}  // namespace
}  // namespace engram
