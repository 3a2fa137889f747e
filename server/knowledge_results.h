// What the knowledge use cases (server/knowledge_service.h) answer: plain
// domain values (perception and models types, Eigen vectors, storage
// records), no JSON. The wire layer (server/wire.h) turns each into its
// answer body; an in-process caller (the engram CLI's local mode) reads
// them as they are.
#ifndef ENGRAM_SERVER_KNOWLEDGE_RESULTS_H_
#define ENGRAM_SERVER_KNOWLEDGE_RESULTS_H_

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "models/affordance_memory.h"
#include "models/category_model.h"
#include "models/grasp_memory.h"
#include "perception/good.h"
#include "storage/knowledge_store.h"

namespace engram::server {

/// The inputs a use case's error can be about. Such an error's message
/// starts with the input's name and ": " ("cloud: no point fell inside the
/// GOOD grid"); the wire layer (wire::NameInput) puts the field of the
/// request that carried the input in its place ("/cloud: ...").
inline constexpr char kCloudInput[] = "cloud";
inline constexpr char kPoseInput[] = "pose";

/// The affordance memory's answer for a view: a taught affordance, or
/// models::kUnknownAffordance (known false). `distance` and
/// `nearest_instance` are absent when no instance has been taught, or when
/// the caller named the affordance itself (PlanGrasp).
struct AffordanceResult {
  std::string name = models::kUnknownAffordance;
  bool known = false;
  std::optional<double> distance;
  std::optional<int64_t> nearest_instance;
};

/// ask-category: KnowledgeService::Recognize.
struct Recognition {
  /// The category, or models::kUnknownCategory when the object is none of
  /// the taught ones; absent when nothing has been taught yet, and then
  /// `reason` says why.
  std::optional<std::string> category;
  std::string reason;
  /// False for Unknown (and before anything is taught).
  bool known = false;
  /// The best category even when Unknown.
  std::optional<std::string> nearest;
  /// The probability that `category` is right (models::CategoryAnswer).
  std::optional<double> confidence;
  /// The open-set rule's score (grows with novelty; Unknown above the
  /// rule's threshold).
  std::optional<double> novelty;
  /// The `top` best categories, posterior descending.
  std::vector<models::CategoryScore> scores;
  AffordanceResult affordance;
  /// The view's GOOD box, in the cloud's frame (metres), and its points.
  Eigen::Vector3d box_center = Eigen::Vector3d::Zero();
  Eigen::Vector3d box_dimensions = Eigen::Vector3d::Zero();
  size_t points = 0;
  std::string frame;
};

/// teach-category / correct-category: KnowledgeService::TeachView.
struct TeachViewResult {
  int64_t view_id = 0;
  std::string category;
  bool correction = false;
  bool created_category = false;
  /// The category's views after this one.
  size_t category_views = 0;
  /// The id of the change in the change log
  /// (KnowledgeService::applied_change).
  int64_t change = 0;
};

/// KnowledgeService::DeleteCategory.
struct CategoryDeletion {
  size_t views_removed = 0;
  int64_t change = 0;
};

/// teach-affordance: KnowledgeService::TeachAffordance.
struct AffordanceTeachResult {
  int64_t instance_id = 0;
  std::string affordance;
  /// The affordance's instances after this one.
  size_t affordance_instances = 0;
  int64_t change = 0;
};

/// teach-grasp: KnowledgeService::TeachGrasp.
struct GraspTeachResult {
  int64_t template_id = 0;
  std::string affordance;
  /// The key point found on the object, in the cloud's frame W.
  Eigen::Vector3d key_point_W = Eigen::Vector3d::Zero();
  /// The key point's neighbourhood radius, metres.
  double radius = 0;
  int64_t change = 0;
};

/// grasp: KnowledgeService::PlanGrasp.
struct GraspPlanResult {
  bool found = false;
  /// Why there is no grasp; empty when found.
  std::string reason;
  /// The affordance whose templates were used.
  AffordanceResult affordance;
  /// The best grasp (when found) and the further ones, score ascending.
  std::optional<models::GraspCandidate> grasp;
  std::vector<models::GraspCandidate> alternatives;
  std::string frame;
};

struct CategoryCount {
  std::string name;
  size_t views = 0;
  size_t corrections = 0;
};
/// Every category, sorted by name: KnowledgeService::ListCategories.
struct CategoryCounts {
  std::vector<CategoryCount> categories;
  size_t total_views = 0;
};

/// One category's views without clouds, in the order they were taught:
/// KnowledgeService::GetCategory.
struct CategoryDetail {
  std::string name;
  size_t corrections = 0;
  std::vector<storage::ViewRecord> views;
};

/// The newest views of a category with thinned clouds (what the web
/// console draws): KnowledgeService::CategoryViews.
struct ViewPage {
  std::string name;
  /// All the category's views, not only those in `newest`.
  size_t views = 0;
  /// Newest first; each cloud evenly thinned, `point_count` its points
  /// before thinning.
  std::vector<storage::ViewRecord> newest;
};

/// One page of the audit log, newest first: KnowledgeService::Audit.
struct AuditPage {
  std::vector<storage::AuditEntry> entries;
  /// `before` for the next page; absent at the end.
  std::optional<int64_t> next_before;
};

struct AffordanceCount {
  std::string name;
  size_t instances = 0;
  size_t grasp_templates = 0;
};
/// The taught affordances, sorted by name, and the rule that answers
/// Unknown: KnowledgeService::ListAffordances.
struct AffordanceCounts {
  std::vector<AffordanceCount> affordances;
  size_t instances = 0;
  models::UnknownRule unknown_rule = models::UnknownRule::kAbsolute;
  /// The distance in force now (the relative rule's moves with what has
  /// been taught).
  double unknown_threshold = 0;
};

/// The whole knowledge base with its raw clouds, in the order it was
/// taught: KnowledgeService::Export.
struct KnowledgeExport {
  std::vector<storage::ViewRecord> views;
  std::vector<storage::AffordanceRecord> instances;
  std::vector<storage::GraspRecord> grasps;
  /// The knowledge base's GOOD, for information (an importer recomputes).
  perception::GoodParams good;
  /// UTC, ISO 8601.
  std::string exported_at;
};

/// What an import added: KnowledgeService::CommitImport.
struct ImportCounts {
  size_t views = 0;
  size_t new_categories = 0;
  size_t affordance_instances = 0;
  size_t grasp_templates = 0;
  /// The last change of the import (0 when it added nothing).
  int64_t change = 0;
};

}  // namespace engram::server

#endif  // ENGRAM_SERVER_KNOWLEDGE_RESULTS_H_
