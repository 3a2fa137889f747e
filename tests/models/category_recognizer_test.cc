#include "models/category_recognizer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "common/random.h"
#include "tests/testing/status_matchers.h"

namespace engram::models {
namespace {

constexpr size_t kBins = 3 * 25;

// A GOOD-like histogram: three blocks of 25 bins, each summing to 1, drawn
// around a category's centre (a bump at bin `centre` of every block) with
// per-view noise.
std::vector<float> Histogram(int centre, Rng& rng, double noise = 0.25) {
  std::vector<float> h(kBins);
  for (int block = 0; block < 3; ++block) {
    double sum = 0;
    std::vector<double> v(25);
    for (int i = 0; i < 25; ++i) {
      const double d = (i - centre - block) / 2.5;
      v[static_cast<size_t>(i)] =
          std::exp(-d * d) + noise * rng.Uniform() + 0.01;
      sum += v[static_cast<size_t>(i)];
    }
    for (int i = 0; i < 25; ++i) {
      h[static_cast<size_t>(block * 25 + i)] =
          static_cast<float>(v[static_cast<size_t>(i)] / sum);
    }
  }
  return h;
}

// A colour histogram of 8 bins peaked at `bin`.
std::vector<float> Colour(int bin, Rng& rng) {
  std::vector<float> c(8);
  double sum = 0;
  for (int i = 0; i < 8; ++i) {
    const double v = (i == bin ? 4.0 : 0.1) + 0.2 * rng.Uniform();
    c[static_cast<size_t>(i)] = static_cast<float>(v);
    sum += v;
  }
  for (float& x : c) x = static_cast<float>(x / sum);
  return c;
}

ViewFeatures View(int centre, Rng& rng, double noise = 0.25) {
  return {Histogram(centre, rng, noise), 3000, {}};
}

TEST(CategoryRecognizerTest, ClosedSetShapeAnswersAreTheModelsBitForBit) {
  RecognizerParams params;
  params.rule = CategoryRule::kNone;
  CategoryRecognizer recognizer(params);
  CategoryModel model(params.shape);
  Rng rng(1);
  for (int k = 0; k < 4; ++k) {
    for (int v = 0; v < 5; ++v) {
      const ViewFeatures f = View(4 * k, rng);
      const std::string name = "c" + std::to_string(k);
      ASSERT_OK(recognizer.Teach(name, f));
      ASSERT_OK(model.Teach(name, f.shape, f.points_used));
    }
  }
  recognizer.UpdateCalibration();
  for (int q = 0; q < 10; ++q) {
    const ViewFeatures f = View(q * 2, rng);
    StatusOr<CategoryAnswer> a = recognizer.Classify(f);
    StatusOr<Classification> c = model.Classify(f.shape, f.points_used);
    ASSERT_OK(a);
    ASSERT_OK(c);
    EXPECT_TRUE(a->known);
    EXPECT_EQ(a->category, c->category);
    ASSERT_EQ(a->scores.size(), c->scores.size());
    for (size_t i = 0; i < a->scores.size(); ++i) {
      EXPECT_EQ(a->scores[i].category, c->scores[i].category);
      EXPECT_EQ(a->scores[i].log_likelihood, c->scores[i].log_likelihood);
      EXPECT_EQ(a->scores[i].posterior, c->scores[i].posterior);
    }
  }
}

class OpenSetRules : public ::testing::TestWithParam<CategoryRule> {};

TEST_P(OpenSetRules, FarFromEveryTaughtCategoryIsUnknown) {
  RecognizerParams params;
  params.rule = GetParam();
  params.unknown_threshold =
      GetParam() == CategoryRule::kNearestView ? 2.0 : 3.0;
  CategoryRecognizer recognizer(params);
  Rng rng(2);
  for (int k = 0; k < 3; ++k) {
    for (int v = 0; v < 12; ++v) {
      ASSERT_OK(recognizer.Teach("c" + std::to_string(k), View(6 * k, rng)));
    }
  }
  recognizer.UpdateCalibration();
  int known_right = 0, unknown = 0;
  for (int q = 0; q < 10; ++q) {
    for (int k = 0; k < 3; ++k) {
      StatusOr<CategoryAnswer> a = recognizer.Classify(View(6 * k, rng));
      ASSERT_OK(a);
      known_right += a->known && a->category == "c" + std::to_string(k);
      EXPECT_GE(a->confidence, 0.0);
      EXPECT_LE(a->confidence, 1.0);
    }
    // Centre 20 is two bumps away from the last taught one.
    StatusOr<CategoryAnswer> far = recognizer.Classify(View(20, rng));
    ASSERT_OK(far);
    if (!far->known) {
      ++unknown;
      EXPECT_EQ(far->category, kUnknownCategory);
      EXPECT_NE(far->nearest, kUnknownCategory);
    }
  }
  EXPECT_GE(known_right, 28) << "of 30 views of taught categories";
  EXPECT_GE(unknown, 9) << "of 10 views of an untaught one";
}

INSTANTIATE_TEST_SUITE_P(Rules, OpenSetRules,
                         ::testing::Values(CategoryRule::kNearestView,
                                           CategoryRule::kRelativeLikelihood));

TEST(CategoryRecognizerTest, ConfidenceCurvesAreFittedOnTheStoredViews) {
  CategoryRecognizer recognizer;
  Rng rng(3);
  // Before any fit: the default curves.
  EXPECT_EQ(recognizer.calibration().known_examples, 0u);
  for (int k = 0; k < 6; ++k) {
    for (int v = 0; v < 10; ++v) {
      // Overlapping categories, so that replayed answers are sometimes
      // wrong and both outcomes exist.
      ASSERT_OK(
          recognizer.Teach("c" + std::to_string(k), View(2 * k, rng, 0.6)));
    }
  }
  recognizer.UpdateCalibration();
  const Calibration& c = recognizer.calibration();
  EXPECT_EQ(c.fitted_views, 60u);
  EXPECT_EQ(c.fitted_categories, 6u);
  EXPECT_GT(c.known_examples, 0u);
  // More novelty means less confidence in a known answer.
  EXPECT_LT(c.known[1], 0.0);
}

TEST(CategoryRecognizerTest, SameTeachesGiveIdenticalAnswers) {
  auto build = [] {
    CategoryRecognizer r;
    Rng rng(4);
    for (int v = 0; v < 30; ++v) {
      const int k = v % 3;
      KS_CHECK(r.Teach("c" + std::to_string(k), View(5 * k, rng)).ok());
      r.UpdateCalibration();
    }
    return r;
  };
  const CategoryRecognizer a = build();
  const CategoryRecognizer b = build();
  Rng rng(5);
  for (int q = 0; q < 8; ++q) {
    const ViewFeatures f = View(q * 2, rng);
    StatusOr<CategoryAnswer> x = a.Classify(f);
    StatusOr<CategoryAnswer> y = b.Classify(f);
    ASSERT_OK(x);
    ASSERT_OK(y);
    EXPECT_EQ(x->category, y->category);
    EXPECT_EQ(x->confidence, y->confidence);
    EXPECT_EQ(x->novelty, y->novelty);
  }
}

TEST(CategoryRecognizerTest, ColourSeparatesCategoriesOfOneShape) {
  RecognizerParams params;
  params.colour_mass = 3000;
  params.rule = CategoryRule::kNone;
  CategoryRecognizer with_colour(params);
  params.colour_mass = 0;
  CategoryRecognizer shape_only(params);
  Rng rng(6);
  for (int v = 0; v < 10; ++v) {
    for (int k = 0; k < 2; ++k) {
      ViewFeatures f = View(8, rng);
      f.colour = Colour(k == 0 ? 1 : 6, rng);
      const std::string name = k == 0 ? "red_can" : "blue_can";
      ASSERT_OK(with_colour.Teach(name, f));
      ASSERT_OK(shape_only.Teach(name, f));
    }
  }
  EXPECT_EQ(with_colour.colour_length(), 8u);
  EXPECT_EQ(shape_only.colour_length(), 0u);
  int right_colour = 0, right_shape = 0;
  for (int q = 0; q < 20; ++q) {
    ViewFeatures f = View(8, rng);
    const bool red = q % 2 == 0;
    f.colour = Colour(red ? 1 : 6, rng);
    const std::string truth = red ? "red_can" : "blue_can";
    right_colour += with_colour.Classify(f)->category == truth;
    right_shape += shape_only.Classify(f)->category == truth;
    // A view without colour is still answered, by shape alone.
    ViewFeatures plain = f;
    plain.colour.clear();
    EXPECT_OK(with_colour.Classify(plain).status());
  }
  EXPECT_EQ(right_colour, 20);
  EXPECT_LT(right_shape, 16);
}

TEST(CategoryRecognizerTest, BadColourLengthChangesNothing) {
  RecognizerParams params;
  params.colour_mass = 1000;
  CategoryRecognizer r(params);
  Rng rng(7);
  ViewFeatures f = View(3, rng);
  f.colour = Colour(2, rng);
  ASSERT_OK(r.Teach("a", f));
  ViewFeatures bad = View(3, rng);
  bad.colour = std::vector<float>(5, 0.2f);
  EXPECT_EQ(r.Teach("b", bad).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(r.TotalViews(), 1u);
  EXPECT_EQ(r.Categories(), std::vector<std::string>{"a"});
  EXPECT_EQ(r.Classify(bad).status().code(), StatusCode::kInvalidArgument);
}

TEST(CategoryRecognizerTest, ForgetRemovesTheCategoryAndItsViews) {
  CategoryRecognizer r;
  Rng rng(8);
  for (int v = 0; v < 6; ++v) {
    ASSERT_OK(r.Teach("a", View(2, rng)));
    ASSERT_OK(r.Teach("b", View(12, rng)));
  }
  r.UpdateCalibration();
  ASSERT_OK(r.Forget("a"));
  r.UpdateCalibration();
  EXPECT_EQ(r.TotalViews(), 6u);
  StatusOr<CategoryAnswer> a = r.Classify(View(2, rng));
  ASSERT_OK(a);
  EXPECT_EQ(a->nearest, "b");
  EXPECT_EQ(r.Forget("a").code(), StatusCode::kNotFound);
}

TEST(CategoryRecognizerTest, NothingTaughtIsFailedPrecondition) {
  CategoryRecognizer r;
  Rng rng(9);
  EXPECT_EQ(r.Classify(View(1, rng)).status().code(),
            StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace engram::models
