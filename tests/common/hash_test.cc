#include "common/hash.h"

#include <gtest/gtest.h>

namespace engram {
namespace {

// The published FNV-1a 64 test vectors and SplitMix64's first outputs: a
// change here renames every descriptor cache file and reseeds every
// generated dataset.
TEST(HashTest, Fnv1a64MatchesThePublishedVectors) {
  EXPECT_EQ(Fnv1a64(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(Fnv1a64("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(Fnv1a64("foobar"), 0x85944171f73967e8ull);
}

TEST(HashTest, SplitMix64MatchesTheReferenceGenerator) {
  EXPECT_EQ(SplitMix64(0), 0xe220a8397b1dcdafull);
  EXPECT_EQ(SplitMix64(1), 0x910a2dec89025cc1ull);
}

}  // namespace
}  // namespace engram
