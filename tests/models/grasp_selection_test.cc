#include "models/grasp_selection.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>

#include "models/affordance_memory.h"

namespace engram::models {
namespace {

using ::testing::HasSubstr;

// Only the fields selection reads: the affordance, the spin-image
// parameters and the stored view.
GraspTemplate Template(const std::string& affordance,
                       std::vector<float> view = {0.f, 0.f, 0.f}) {
  GraspTemplate t;
  t.affordance = affordance;
  t.view_descriptor = std::move(view);
  return t;
}

std::vector<int64_t> Ids(const TemplateSelection& selection) {
  std::vector<int64_t> ids;
  for (const auto& [id, t] : selection.templates) ids.push_back(id);
  return ids;
}

class GraspSelectionTest : public ::testing::Test {
 protected:
  GraspSelectionTest() {
    templates_[5] = Template("side", {1.f, 0.f, 0.f});
    templates_[2] = Template("top", {0.f, 1.f, 0.f});
    templates_[9] = Template("side", {0.f, 1.f, 0.f});
    // Made with another support length: never comparable.
    GraspTemplate other = Template("side", {0.f, 0.f, 1.f});
    other.support_length = 0.05;
    templates_[1] = other;
  }
  std::map<int64_t, GraspTemplate> templates_;
  perception::SpinImageParams spin_;
};

TEST_F(GraspSelectionTest, OnlyTemplatesOfThePlansSpinImageAreUsable) {
  EXPECT_TRUE(MadeWithSpinImage(templates_.at(5), spin_));
  EXPECT_FALSE(MadeWithSpinImage(templates_.at(1), spin_));
  GraspTemplate narrow = Template("side");
  narrow.spin_image_width = 6;
  EXPECT_FALSE(MadeWithSpinImage(narrow, spin_));
}

TEST_F(GraspSelectionTest, ByAffordanceTakesThatAffordanceInIdOrder) {
  const TemplateSelection side = SelectByAffordance(templates_, "side", spin_);
  EXPECT_EQ(side.affordance, "side");
  EXPECT_EQ(Ids(side), (std::vector<int64_t>{5, 9}));
  EXPECT_TRUE(side.reason.empty());
  EXPECT_EQ(side.templates[0].second, &templates_.at(5));

  const TemplateSelection none = SelectByAffordance(templates_, "pour", spin_);
  EXPECT_EQ(none.affordance, "pour");
  EXPECT_TRUE(none.templates.empty());
  EXPECT_THAT(none.reason, HasSubstr("no grasp template for affordance "
                                     "'pour'"));

  const TemplateSelection unknown =
      SelectByAffordance(templates_, kUnknownAffordance, spin_);
  EXPECT_EQ(unknown.affordance, kUnknownAffordance);
  EXPECT_TRUE(unknown.templates.empty());
  EXPECT_THAT(unknown.reason, HasSubstr("affordance is Unknown"));
}

TEST_F(GraspSelectionTest, AllTemplatesTakesEveryUsableOne) {
  const TemplateSelection all = SelectAllTemplates(templates_, spin_);
  EXPECT_EQ(all.affordance, "*");
  EXPECT_EQ(Ids(all), (std::vector<int64_t>{2, 5, 9}));
  const TemplateSelection empty = SelectAllTemplates({}, spin_);
  EXPECT_EQ(empty.affordance, "*");
  EXPECT_TRUE(empty.templates.empty());
  EXPECT_EQ(empty.reason, "no grasp template has been taught");
}

TEST_F(GraspSelectionTest, MostSimilarViewTakesEveryTemplateOfTheNearestView) {
  // Templates 2 and 9 share the view (0, 1, 0); the target is nearest it.
  const TemplateSelection near =
      SelectMostSimilarView(templates_, {0.1f, 0.8f, 0.1f}, spin_);
  EXPECT_EQ(Ids(near), (std::vector<int64_t>{2, 9}));
  EXPECT_EQ(near.affordance, "top");  // the first one's
  // Nearest (1, 0, 0): template 5 alone; template 1's view (0, 0, 1) would
  // be nearer to this target but is unusable.
  const TemplateSelection first =
      SelectMostSimilarView(templates_, {0.6f, 0.f, 0.7f}, spin_);
  EXPECT_EQ(Ids(first), (std::vector<int64_t>{5}));
  EXPECT_EQ(first.affordance, "side");
  // A descriptor of another length matches nothing.
  const TemplateSelection none =
      SelectMostSimilarView(templates_, {1.f, 0.f}, spin_);
  EXPECT_TRUE(none.templates.empty());
  EXPECT_TRUE(none.affordance.empty());
  EXPECT_EQ(none.reason, "no grasp template has been taught");
}

}  // namespace
}  // namespace engram::models
