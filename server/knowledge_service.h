// KnowledgeService: the use cases of the knowledge server, independent of
// HTTP (docs/design.md section 1): teach-category, correct-category,
// ask-category, teach-affordance, teach-grasp, grasp, and export/import of
// the whole knowledge base.
//
// It owns the three learners (category model, affordance memory, grasp
// memory) in memory and keeps them equal to what the KnowledgeStore holds:
// at Open they are rebuilt from the database by replaying every stored view,
// instance and template in the order it was taught, so a restart changes no
// answer. A write computes its descriptors outside any lock, then, under one
// writer mutex, commits to the database (durable before it returns) and
// applies the change to the learners under a short exclusive lock; an
// acknowledged teach is therefore on disk before the caller sees success,
// and a failed commit changes nothing.
//
// The knowledge base's GOOD parameters are stored in it (settings
// good.bins and good.sign_rule) when it is created; an existing database
// keeps its own, whatever ServiceOptions says, because its descriptors were
// computed with them.
//
// Thread-safe: readers (Recognize, PlanGrasp, lists) share a lock and never
// wait for each other; writers are serialised and hold the exclusive lock
// only for the in-memory update. Scenes and TrackIDs are a use-case
// file beside this one (scene_service.h), reusing these learners.
#ifndef ENGRAM_SERVER_KNOWLEDGE_SERVICE_H_
#define ENGRAM_SERVER_KNOWLEDGE_SERVICE_H_

#include <Eigen/Core>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <shared_mutex>
#include <string>

#include "api/cloud.h"
#include "api/messages.h"
#include "common/status.h"
#include "models/affordance_memory.h"
#include "models/category_model.h"
#include "models/grasp_memory.h"
#include "perception/good.h"
#include "perception/point_cloud.h"
#include "perception/pose.h"
#include "server/knowledge_summary.h"
#include "storage/knowledge_store.h"

namespace engram::server {

struct ServiceOptions {
  /// GOOD for a new knowledge base (an existing one keeps its own).
  perception::GoodParams good;
  models::CategoryModelParams category;
  models::AffordanceParams affordance;
  models::GraspParams grasp;
  /// Point limits of every cloud in a request or an imported bundle.
  api::CloudLimits limits;
};

class KnowledgeService {
 public:
  /// Rebuilds the learners from `store`. DataLoss for stored rows that do not
  /// decode, InvalidArgument for bad options. @pre store outlives the
  /// service.
  static StatusOr<std::unique_ptr<KnowledgeService>> Open(
      storage::KnowledgeStore* store, const ServiceOptions& options);

  /// teach-category / correct-category: adds the view to `category`
  /// (creating it). InvalidArgument for a bad name or a cloud GOOD rejects
  /// (messages start with "/cloud").
  StatusOr<api::TeachViewResponse> TeachView(
      const std::string& category, const perception::PointCloud& cloud,
      const std::string& frame, bool correction, const std::string& actor);

  /// ask-category: the category (with the `top` best posteriors) and the
  /// affordance of the object. Nothing taught yet is an answer with no
  /// category and a reason, not an error.
  StatusOr<api::RecognizeResponse> Recognize(
      const perception::PointCloud& cloud, const std::string& frame,
      const Eigen::Vector3d& table_normal, int top) const;

  api::CategoryList ListCategories() const;
  /// The category's views (no clouds); NotFound if unknown.
  StatusOr<api::Json> GetCategory(const std::string& name) const;
  /// Deletes the category and its views; NotFound if unknown.
  StatusOr<size_t> DeleteCategory(const std::string& name,
                                  const std::string& actor);
  /// The newest `limit` stored views of the category (newest first) with
  /// their points, each evenly thinned to at most `max_points` and encoded
  /// as xyz32 base64 (docs/api.md "GET /v1/categories/{name}/views"): what
  /// the web console draws. NotFound if unknown.
  StatusOr<api::Json> CategoryViews(const std::string& name, size_t limit,
                                    size_t max_points) const;
  /// One page of the audit log, newest first: rows with id < `before`
  /// (all when nullopt), at most `limit`, and "next_before" for the next
  /// page (null at the end).
  StatusOr<api::Json> Audit(std::optional<int64_t> before, size_t limit) const;

  /// teach-affordance. InvalidArgument for a bad name ("Unknown" included)
  /// or a cloud table-frame GOOD rejects.
  StatusOr<api::TeachAffordanceResponse> TeachAffordance(
      const std::string& affordance, const perception::PointCloud& cloud,
      const std::string& frame, const Eigen::Vector3d& table_normal,
      const std::string& actor);
  api::Json ListAffordances() const;

  /// teach-grasp: stores the template of the end-effector pose X_WG (in the
  /// cloud's frame). FailedPrecondition when the pose does not point at the
  /// object (see models::MakeGraspTemplate).
  StatusOr<api::TeachGraspResponse> TeachGrasp(
      const std::string& affordance, const perception::PointCloud& cloud,
      const std::string& frame, const Eigen::Vector3d& table_normal,
      const perception::Pose& X_WG, const std::string& actor);
  StatusOr<api::Json> ListGrasps() const;

  /// grasp: recognises the affordance (unless given) and plans with its
  /// templates. No template, an Unknown affordance or nothing reachable is
  /// found = false with a reason.
  StatusOr<api::PlanGraspResponse> PlanGrasp(
      const perception::PointCloud& cloud, const std::string& frame,
      const Eigen::Vector3d& table_normal,
      const std::optional<std::string>& affordance,
      const std::optional<models::Workspace>& workspace) const;

  /// The whole knowledge base as one bundle (docs/api.md "Export"), with the
  /// raw views; consistent (taken under the writer mutex).
  StatusOr<api::Json> Export() const;
  /// Adds a bundle's views, instances and templates, recomputing their
  /// descriptors and templates with this server's parameters; all or
  /// nothing. InvalidArgument naming the field for a malformed bundle.
  /// Returns what was added.
  StatusOr<api::Json> Import(const api::Json& bundle, const std::string& actor);

  KnowledgeSummary Summary() const;
  /// Descriptor and learner parameters, for /v1/info.
  api::Json Parameters() const;
  const api::CloudLimits& limits() const { return options_.limits; }

 private:
  KnowledgeService(storage::KnowledgeStore* store, ServiceOptions options);
  Status Rebuild();

  storage::KnowledgeStore* store_;
  ServiceOptions options_;

  // Serialises writes: database commit, then learner update, in one order.
  mutable std::mutex write_mu_;
  // Guards the learners and the correction counts.
  mutable std::shared_mutex mu_;
  models::CategoryModel categories_;
  models::AffordanceMemory affordances_;
  models::GraspMemory grasps_;
  std::map<std::string, size_t> corrections_;
  size_t total_corrections_ = 0;
};

}  // namespace engram::server

#endif  // ENGRAM_SERVER_KNOWLEDGE_SERVICE_H_
