// Template selection: which stored grasp templates a plan draws on.
//
// A plan matches the target against a set of templates, and which set is the
// experiment (Kasaei et al. ICRA 2019, section IV-B): the templates of the
// recognised affordance (the paper's approach), every template (the baseline
// without affordance recognition), or the templates taught on the stored
// view most similar to the target (Shafii et al. 2016). One function per
// GraspSelection value. Only templates made with the plan's spin-image
// parameters are candidates: their features are comparable with the
// target's. An empty selection is a normal outcome, carrying the reason a
// plan reports.
//
// Pure functions over borrowed templates: thread-safe while the map is not
// modified.
#ifndef ENGRAM_MODELS_GRASP_SELECTION_H_
#define ENGRAM_MODELS_GRASP_SELECTION_H_

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "models/grasp_memory.h"
#include "perception/spin_image.h"

namespace engram::models {

/// The templates chosen for a plan, borrowed from the memory's map.
struct TemplateSelection {
  /// What GraspPlan::affordance reports: the requested affordance for
  /// SelectByAffordance, "*" for SelectAllTemplates, the most similar view's
  /// affordance for SelectMostSimilarView (empty when nothing was chosen).
  std::string affordance;
  /// (id, template), in id order. The pointers live as long as the map.
  std::vector<std::pair<int64_t, const GraspTemplate*>> templates;
  /// Why nothing was chosen; empty when `templates` is not.
  std::string reason;
};

/// Whether `t` was made with `spin_image` (width and support length), so
/// that its features compare with a target's computed with them.
bool MadeWithSpinImage(const GraspTemplate& t,
                       const perception::SpinImageParams& spin_image);

/// kByAffordance: the usable templates whose affordance is `affordance`.
/// Nothing is chosen for "Unknown" (the affordance memory did not recognise
/// the view), nor when no usable template has that affordance.
TemplateSelection SelectByAffordance(
    const std::map<int64_t, GraspTemplate>& templates,
    const std::string& affordance,
    const perception::SpinImageParams& spin_image);

/// kAllTemplates: every usable template, whatever its affordance.
TemplateSelection SelectAllTemplates(
    const std::map<int64_t, GraspTemplate>& templates,
    const perception::SpinImageParams& spin_image);

/// kMostSimilarView: the usable templates whose stored view descriptor is
/// nearest to `target_view` (squared Euclidean distance; every template
/// taught on that same view joins). Templates whose descriptor has another
/// length than `target_view` are skipped.
TemplateSelection SelectMostSimilarView(
    const std::map<int64_t, GraspTemplate>& templates,
    const std::vector<float>& target_view,
    const perception::SpinImageParams& spin_image);

}  // namespace engram::models

#endif  // ENGRAM_MODELS_GRASP_SELECTION_H_
