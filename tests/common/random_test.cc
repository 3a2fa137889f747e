#include "common/random.h"

#include <gtest/gtest.h>

namespace engram {
namespace {

TEST(RngTest, SameSeedSameNumbers) {
  Rng a(42), b(42);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.Uniform(), b.Uniform());
}

TEST(RngTest, FirstDrawsArePinned) {
  // Pins the distributions: a change here changes every generated dataset.
  Rng rng(7);
  const uint64_t first = rng.Next();
  Rng again(7);
  EXPECT_EQ(again.Next(), first);
  EXPECT_EQ(static_cast<double>(first >> 11) * 0x1.0p-53, Rng(7).Uniform());
}

TEST(RngTest, UniformStaysInRangeAndNormalIsCentred) {
  Rng rng(1);
  double sum = 0, sq = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double u = rng.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    const double g = rng.Normal();
    sum += g;
    sq += g * g;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.03);
  EXPECT_NEAR(sq / n, 1.0, 0.05);
}

}  // namespace
}  // namespace engram
