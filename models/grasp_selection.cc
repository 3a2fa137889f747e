#include "models/grasp_selection.h"

#include <limits>

#include "models/affordance_memory.h"

namespace engram::models {

bool MadeWithSpinImage(const GraspTemplate& t,
                       const perception::SpinImageParams& spin_image) {
  return t.spin_image_width == spin_image.image_width &&
         t.support_length == spin_image.support_length;
}

TemplateSelection SelectByAffordance(
    const std::map<int64_t, GraspTemplate>& templates,
    const std::string& affordance,
    const perception::SpinImageParams& spin_image) {
  TemplateSelection selection;
  selection.affordance = affordance;
  if (affordance == kUnknownAffordance) {
    selection.reason =
        "the object's affordance is Unknown: teach its affordance "
        "(teach-affordance) and a grasp (teach-grasp) first";
    return selection;
  }
  for (const auto& [id, t] : templates) {
    if (t.affordance == affordance && MadeWithSpinImage(t, spin_image)) {
      selection.templates.emplace_back(id, &t);
    }
  }
  if (selection.templates.empty()) {
    selection.reason = "no grasp template for affordance '" + affordance +
                       "': teach a grasp (teach-grasp) for it";
  }
  return selection;
}

TemplateSelection SelectAllTemplates(
    const std::map<int64_t, GraspTemplate>& templates,
    const perception::SpinImageParams& spin_image) {
  TemplateSelection selection;
  selection.affordance = "*";
  for (const auto& [id, t] : templates) {
    if (MadeWithSpinImage(t, spin_image)) {
      selection.templates.emplace_back(id, &t);
    }
  }
  if (selection.templates.empty()) {
    selection.reason = "no grasp template has been taught";
  }
  return selection;
}

TemplateSelection SelectMostSimilarView(
    const std::map<int64_t, GraspTemplate>& templates,
    const std::vector<float>& target_view,
    const perception::SpinImageParams& spin_image) {
  TemplateSelection selection;
  double best = std::numeric_limits<double>::infinity();
  for (const auto& [id, t] : templates) {
    if (!MadeWithSpinImage(t, spin_image) ||
        t.view_descriptor.size() != target_view.size()) {
      continue;
    }
    double d = 0.0;
    for (size_t i = 0; i < t.view_descriptor.size(); ++i) {
      const double diff = static_cast<double>(t.view_descriptor[i]) -
                          static_cast<double>(target_view[i]);
      d += diff * diff;
    }
    if (d < best) {
      best = d;
      selection.templates.clear();
    }
    // Every template taught on that same view joins.
    if (d == best) selection.templates.emplace_back(id, &t);
  }
  if (selection.templates.empty()) {
    selection.reason = "no grasp template has been taught";
    return selection;
  }
  selection.affordance = selection.templates.front().second->affordance;
  return selection;
}

}  // namespace engram::models
