// KnowledgeService: the use cases of the knowledge server, independent of
// HTTP (docs/design.md section 1): teach-category, correct-category,
// ask-category, teach-affordance, teach-grasp, grasp, and export/import of
// the whole knowledge base.
//
// It owns the three learners (category model, affordance memory, grasp
// memory) in memory and keeps them equal to what the KnowledgeStore holds:
// at Open they are rebuilt from one point in time of the database by
// replaying every stored view, instance and template in the order it was
// taught, so a restart changes no answer. From then on the learners change
// only by applying the store's change log in id order (CatchUp), the
// changes this process made as well as those of other processes serving
// the same database (replicas on PostgreSQL, docs/fleet.md): every process
// that has applied the same changes holds the same learners and gives the
// same answers, byte for byte. A write computes its descriptors outside any
// lock, then, under one writer mutex, commits to the database (durable
// before it returns) and catches up through its own change, applying under
// a short exclusive lock; an acknowledged teach is therefore on disk, and
// in this process's answers, before the caller sees success, and a failed
// commit changes nothing. (Should the database become unreachable between
// the commit and reading the change back, the write still succeeds and the
// learners take it at the next CatchUp.)
//
// The settings that shape answers (GOOD, the category counts, the
// affordance Unknown rule) are stored in the knowledge base when it is
// created; an existing one keeps its own, and refuses options that were
// chosen otherwise (server/knowledge_settings.h).
//
// It takes and answers domain values (server/knowledge_results.h) and knows
// nothing of JSON or HTTP: the wire layer (server/wire.h) decodes requests
// and encodes answers. Where a use case rejects its cloud or pose, the
// error names the input ("cloud: ...", "pose: ...", kCloudInput and
// kPoseInput in server/knowledge_results.h) and the wire layer turns the
// name into the request's field.
//
// Thread-safe: readers (Recognize, PlanGrasp, lists) share a lock and never
// wait for each other; writers are serialised and hold the exclusive lock
// only for the in-memory update. The lock prefers the writer: once a teach
// waits for it, readers that come after wait behind it, so overlapping
// readers cannot keep a teach out. Scenes and TrackIDs are a use-case
// file beside this one (scene_service.h), reusing these learners.
#ifndef ENGRAM_SERVER_KNOWLEDGE_SERVICE_H_
#define ENGRAM_SERVER_KNOWLEDGE_SERVICE_H_

#include <Eigen/Core>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>

#include "common/cloud_limits.h"
#include "common/status.h"
#include "common/writer_preferring_shared_mutex.h"
#include "models/affordance_memory.h"
#include "models/category_model.h"
#include "models/category_recognizer.h"
#include "models/grasp_memory.h"
#include "perception/good.h"
#include "perception/point_cloud.h"
#include "perception/pose.h"
#include "server/knowledge_results.h"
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
  CloudLimits limits;
  /// The settings the caller chose (the flag names: bins, count-mode,
  /// scaled-mass, unknown-threshold, relative-threshold): an existing
  /// knowledge base that stores another value for one is refused at Open;
  /// the others take the stored value (server/knowledge_settings.h).
  std::set<std::string> chosen;
};

class KnowledgeService;

/// A bundle's entries on their way in, each with the descriptor this
/// knowledge base computed for it (KnowledgeService::PrepareImport); nothing is
/// stored until KnowledgeService::CommitImport.
class PendingImport {
 public:
  size_t views() const { return batch_.views.size(); }
  size_t affordance_instances() const {
    return batch_.affordance_instances.size();
  }
  size_t grasp_templates() const { return batch_.grasp_templates.size(); }

 private:
  friend class KnowledgeService;
  storage::ImportBatch batch_;
};

// Every name a use case takes (category, affordance) is valid by the rule
// of common/names.h: the caller has checked it (the wire layer, once per
// request), and a use case given an invalid one stops the program
// (KS_CHECK), as for any other broken precondition.
class KnowledgeService {
 public:
  /// Rebuilds the learners from `store`. DataLoss for stored rows that do not
  /// decode, InvalidArgument for bad options. @pre store outlives the
  /// service.
  static StatusOr<std::unique_ptr<KnowledgeService>> Open(
      storage::KnowledgeStore* store, const ServiceOptions& options);

  /// teach-category / correct-category: adds the view to `category`
  /// (creating it). InvalidArgument "cloud: ..." for a cloud GOOD rejects;
  /// the store's error when the commit fails (nothing changes then).
  StatusOr<TeachViewResult> TeachView(const std::string& category,
                                      const perception::PointCloud& cloud,
                                      const std::string& frame, bool correction,
                                      const std::string& actor);

  /// ask-category: the category (with the `top` best posteriors) and the
  /// affordance of the object. Nothing taught yet is an answer with no
  /// category and a reason, not an error.
  StatusOr<Recognition> Recognize(const perception::PointCloud& cloud,
                                  const std::string& frame,
                                  const Eigen::Vector3d& table_normal,
                                  int top) const;

  CategoryCounts ListCategories() const;
  /// The category's views (no clouds); NotFound if unknown.
  StatusOr<CategoryDetail> GetCategory(const std::string& name) const;
  /// Deletes the category and its views; NotFound if unknown.
  StatusOr<CategoryDeletion> DeleteCategory(const std::string& name,
                                            const std::string& actor);
  /// The newest `limit` stored views of the category (newest first) with
  /// their points, each evenly thinned to at most `max_points` (docs/api.md
  /// "GET /v1/categories/{name}/views"): what the web console draws. Only
  /// those views are read and decoded (KnowledgeStore::LoadNewestViews).
  /// NotFound if unknown. @pre limit > 0 and max_points > 0.
  StatusOr<ViewPage> CategoryViews(const std::string& name, size_t limit,
                                   size_t max_points) const;
  /// One page of the audit log, newest first: rows with id < `before`
  /// (all when nullopt), at most `limit`, and where the next page starts.
  /// @pre limit > 0.
  StatusOr<AuditPage> Audit(std::optional<int64_t> before, size_t limit) const;

  /// teach-affordance. InvalidArgument "cloud: ..." for a cloud
  /// table-frame GOOD rejects. @pre affordance is not
  /// models::kUnknownAffordance.
  StatusOr<AffordanceTeachResult> TeachAffordance(
      const std::string& affordance, const perception::PointCloud& cloud,
      const std::string& frame, const Eigen::Vector3d& table_normal,
      const std::string& actor);
  AffordanceCounts ListAffordances() const;

  /// teach-grasp: stores the template of the end-effector pose X_WG (in the
  /// cloud's frame). "pose: ..." errors for a pose models::MakeGraspTemplate
  /// refuses (FailedPrecondition when it does not point at the object),
  /// InvalidArgument "cloud: ..." for a cloud table-frame GOOD rejects.
  StatusOr<GraspTeachResult> TeachGrasp(const std::string& affordance,
                                        const perception::PointCloud& cloud,
                                        const std::string& frame,
                                        const Eigen::Vector3d& table_normal,
                                        const perception::Pose& X_WG,
                                        const std::string& actor);
  /// Every grasp template, without clouds, in the order taught.
  StatusOr<std::vector<storage::GraspRecord>> ListGrasps() const;

  /// grasp: recognises the affordance (unless given) and plans with its
  /// templates. No template, an Unknown affordance or nothing reachable is
  /// found = false with a reason; InvalidArgument "cloud: ..." for a
  /// cloud the descriptors reject.
  StatusOr<GraspPlanResult> PlanGrasp(
      const perception::PointCloud& cloud, const std::string& frame,
      const Eigen::Vector3d& table_normal,
      const std::optional<std::string>& affordance,
      const std::optional<models::Workspace>& workspace) const;

  /// The whole knowledge base as one bundle (docs/api.md "Export"), with the
  /// raw views; consistent: the store as of one point in time
  /// (KnowledgeStore::LoadContents), read while teaches go on.
  StatusOr<KnowledgeExport> Export() const;
  /// Import of a bundle (docs/api.md "Import"), in two steps, so that a
  /// caller that decodes a bundle entry by entry (wire::DecodeBundle)
  /// refuses it at its first bad entry whatever is wrong with it.
  /// PrepareImport computes one entry's descriptor (a view, an affordance
  /// instance) or template (a grasp, from its p_WG and R_WG) with this
  /// knowledge base's parameters, whatever those of the knowledge base it
  /// came from, and adds the entry to `import`. InvalidArgument when GOOD
  /// rejects the cloud, or the error of models::MakeGraspTemplate for a
  /// grasp pose (FailedPrecondition when it does not point at the object),
  /// naming no field: the caller knows which entry it is; `import` is then
  /// unchanged. @pre an instance's affordance is not
  /// models::kUnknownAffordance; clouds within limits().
  Status PrepareImport(storage::NewView view, PendingImport* import) const;
  Status PrepareImport(storage::NewAffordanceInstance instance,
                       PendingImport* import) const;
  Status PrepareImport(storage::NewGraspTemplate grasp,
                       PendingImport* import) const;
  /// Stores every prepared entry and teaches the learners, all or nothing
  /// (a failed commit changes neither). Returns what was added.
  StatusOr<ImportCounts> CommitImport(PendingImport import,
                                      const std::string& actor);

  /// Applies the changes of the store's change log after applied_change(),
  /// in id order: what other processes on the same database taught or
  /// deleted (a replica's replication thread calls it when the store says
  /// there may be some, server/replication.h). The store's error when it
  /// cannot be read (nothing is applied past the last change read whole).
  Status CatchUp();
  /// The id of the last change of the change log the learners hold.
  int64_t applied_change() const { return applied_.load(); }
  /// Waits until applied_change() >= `change` or `timeout` passed; whether
  /// it got there.
  bool WaitForChange(int64_t change, std::chrono::milliseconds timeout) const;

  KnowledgeSummary Summary() const;
  /// The options in force: the knowledge base's own GOOD, the configured
  /// learners and limits (/v1/info's "parameters").
  const ServiceOptions& options() const { return options_; }
  const CloudLimits& limits() const { return options_.limits; }

 private:
  KnowledgeService(storage::KnowledgeStore* store, ServiceOptions options);
  Status Rebuild();
  // CatchUp with write_mu_ held.
  Status CatchUpLocked();
  // The learners' side of stored rows, with mu_ held exclusively.
  // DataLoss for a row the learners refuse.
  Status ApplyView(const storage::ViewRecord& v);
  Status ApplyAffordance(const storage::AffordanceRecord& a);
  Status ApplyGrasp(const storage::GraspRecord& g);
  void ApplyDeletion(const std::string& category);
  // Sets applied_ and wakes WaitForChange.
  void SetApplied(int64_t change);

  storage::KnowledgeStore* store_;
  ServiceOptions options_;

  // Serialises writes: database commit, then learner update, in one order.
  mutable std::mutex write_mu_;
  // Guards the learners and the correction counts. Writer-preferring, so
  // that a steady stream of recognitions and plans cannot keep a teach out
  // (common/writer_preferring_shared_mutex.h).
  mutable WriterPreferringSharedMutex mu_;
  models::CategoryRecognizer categories_;
  models::AffordanceMemory affordances_;
  models::GraspMemory grasps_;
  std::map<std::string, size_t> corrections_;
  size_t total_corrections_ = 0;

  // The last change applied; written under write_mu_ and applied_mu_.
  std::atomic<int64_t> applied_{0};
  mutable std::mutex applied_mu_;
  mutable std::condition_variable applied_cv_;
};

}  // namespace engram::server

#endif  // ENGRAM_SERVER_KNOWLEDGE_SERVICE_H_
