#include "server/knowledge_service.h"

#include <algorithm>
#include <cstring>
#include <mutex>
#include <set>
#include <shared_mutex>
#include <utility>

#include "common/check.h"
#include "common/clock.h"
#include "common/names.h"
#include "server/knowledge_settings.h"
#include "storage/cloud_blob.h"

namespace engram::server {
namespace {

// The preconditions on names: the wire layer has checked them.
void CheckName(const std::string& name, const char* use_case) {
  KS_CHECK(IsValidName(name)) << use_case << ": name '" << name << "'";
}
void CheckAffordance(const std::string& name, const char* use_case) {
  CheckName(name, use_case);
  KS_CHECK(name != models::kUnknownAffordance)
      << use_case << ": \"Unknown\" as an affordance";
}

AffordanceResult ToResult(const models::AffordanceAnswer& a) {
  AffordanceResult r;
  r.name = a.affordance;
  r.known = a.known;
  r.distance = a.distance;
  r.nearest_instance = a.nearest_instance;
  return r;
}

// `value`, or its error prefixed by the input it is about ("cloud: ...").
template <typename T>
StatusOr<T> Named(StatusOr<T> value, std::string_view context) {
  if (!value.ok()) return value.status().WithContext(context);
  return value;
}

// GOOD of an object view; InvalidArgument when no point counts.
StatusOr<perception::GoodDescriptor> ObjectGood(
    const perception::PointCloud& cloud, const perception::GoodParams& params) {
  ASSIGN_OR_RETURN(perception::GoodDescriptor d,
                   perception::ComputeGood(cloud, params));
  if (d.points_used == 0) {
    return InvalidArgumentError("no point fell inside the GOOD grid");
  }
  return d;
}

StatusOr<models::GraspTemplate> MakeTemplate(
    const perception::PointCloud& cloud, const Eigen::Vector3d& normal,
    const perception::Pose& X_WG, const std::string& affordance,
    const models::GraspParams& params) {
  ASSIGN_OR_RETURN(
      models::GraspTemplate t,
      models::MakeGraspTemplate(cloud, normal, X_WG, affordance, params));
  RETURN_IF_ERROR(models::ValidateTemplate(t));
  return t;
}

// The recognizer of a knowledge base: its naive Bayes settings, the
// open-set rule and confidence of models::RecognizerParams' defaults.
models::RecognizerParams RecognizerParamsOf(
    const models::CategoryModelParams& shape) {
  models::RecognizerParams p;
  p.shape = shape;
  return p;
}

}  // namespace

KnowledgeService::KnowledgeService(storage::KnowledgeStore* store,
                                   ServiceOptions options)
    : store_(store),
      options_(std::move(options)),
      categories_(RecognizerParamsOf(options_.category)),
      affordances_(options_.affordance) {}

StatusOr<std::unique_ptr<KnowledgeService>> KnowledgeService::Open(
    storage::KnowledgeStore* store, const ServiceOptions& options) {
  RETURN_IF_ERROR(models::ValidateParams(options.category));
  RETURN_IF_ERROR(models::ValidateParams(options.affordance));
  RETURN_IF_ERROR(models::ValidateParams(options.grasp));
  ASSIGN_OR_RETURN(const ServiceOptions effective,
                   SettingsOfKnowledgeBase(store, options));
  std::unique_ptr<KnowledgeService> service(
      new KnowledgeService(store, effective));
  RETURN_IF_ERROR(service->Rebuild());
  return service;
}

Status KnowledgeService::ApplyView(const storage::ViewRecord& v) {
  Status s = categories_.Teach(v.category, {v.descriptor, v.points_used, {}});
  if (!s.ok()) {
    return DataLossError("stored view " + std::to_string(v.id) + ": " +
                         s.message());
  }
  if (v.correction) {
    ++corrections_[v.category];
    ++total_corrections_;
  }
  return OkStatus();
}

Status KnowledgeService::ApplyAffordance(const storage::AffordanceRecord& a) {
  Status s = affordances_.Teach(a.id, a.affordance, a.descriptor);
  if (!s.ok()) {
    return DataLossError("stored affordance instance " + std::to_string(a.id) +
                         ": " + s.message());
  }
  return OkStatus();
}

Status KnowledgeService::ApplyGrasp(const storage::GraspRecord& g) {
  perception::Pose X_WG;
  X_WG.position = g.p_WG;
  X_WG.orientation = g.R_WG.normalized();
  StatusOr<models::GraspTemplate> t = Named(
      MakeTemplate(g.cloud, g.table_normal, X_WG, g.affordance, options_.grasp),
      "stored");
  Status s = t.ok() ? grasps_.Add(g.id, *std::move(t)) : t.status();
  if (!s.ok()) {
    return DataLossError("stored grasp template " + std::to_string(g.id) +
                         ": " + s.message());
  }
  return OkStatus();
}

void KnowledgeService::ApplyDeletion(const std::string& category) {
  // Absent when its views were deleted before this process read them.
  if (categories_.ViewCount(category) > 0) {
    const Status s = categories_.Forget(category);
    KS_CHECK(s.ok()) << "Forget of a known category: " << s.ToString();
  }
  auto it = corrections_.find(category);
  if (it != corrections_.end()) {
    total_corrections_ -= it->second;
    corrections_.erase(it);
  }
}

void KnowledgeService::SetApplied(int64_t change) {
  {
    std::lock_guard<std::mutex> lock(applied_mu_);
    applied_.store(change);
  }
  applied_cv_.notify_all();
}

Status KnowledgeService::Rebuild() {
  // One point in time, and the change it includes: CatchUp goes on from
  // there. Only the grasp templates' clouds are needed (a template is made
  // from its cloud; the other learners keep descriptors).
  storage::ContentsOptions what;
  what.view_clouds = false;
  what.affordance_clouds = false;
  ASSIGN_OR_RETURN(storage::KnowledgeContents contents,
                   store_->LoadContents(what));
  std::unique_lock<WriterPreferringSharedMutex> lock(mu_);
  for (const storage::ViewRecord& v : contents.views) {
    RETURN_IF_ERROR(ApplyView(v));
  }
  for (const storage::AffordanceRecord& a : contents.affordance_instances) {
    RETURN_IF_ERROR(ApplyAffordance(a));
  }
  for (const storage::GraspRecord& g : contents.grasp_templates) {
    RETURN_IF_ERROR(ApplyGrasp(g));
  }
  SetApplied(contents.last_change);
  return OkStatus();
}

Status KnowledgeService::CatchUp() {
  std::lock_guard<std::mutex> write(write_mu_);
  return CatchUpLocked();
}

Status KnowledgeService::CatchUpLocked() {
  // Bounds the memory of one batch (an import of thousands of views).
  constexpr size_t kBatch = 512;
  while (true) {
    const int64_t after = applied_.load();
    ASSIGN_OR_RETURN(storage::ChangeBatch batch,
                     store_->LoadChanges(after, kBatch));
    if (batch.changes.empty()) return OkStatus();
    std::map<int64_t, const storage::ViewRecord*> views;
    for (const storage::ViewRecord& v : batch.views) views[v.id] = &v;
    std::map<int64_t, const storage::AffordanceRecord*> instances;
    for (const auto& a : batch.affordance_instances) instances[a.id] = &a;
    std::map<int64_t, const storage::GraspRecord*> grasps;
    for (const auto& g : batch.grasp_templates) grasps[g.id] = &g;
    {
      std::unique_lock<WriterPreferringSharedMutex> lock(mu_);
      for (const storage::ChangeRecord& c : batch.changes) {
        // A row absent from the batch was deleted by a later change, which
        // this batch or the next applies.
        switch (c.kind) {
          case storage::ChangeKind::kView:
            if (auto it = views.find(c.ref_id); it != views.end()) {
              RETURN_IF_ERROR(ApplyView(*it->second));
            }
            break;
          case storage::ChangeKind::kDeleteCategory:
            ApplyDeletion(c.name);
            break;
          case storage::ChangeKind::kAffordanceInstance:
            if (auto it = instances.find(c.ref_id); it != instances.end()) {
              RETURN_IF_ERROR(ApplyAffordance(*it->second));
            }
            break;
          case storage::ChangeKind::kGraspTemplate:
            if (auto it = grasps.find(c.ref_id); it != grasps.end()) {
              RETURN_IF_ERROR(ApplyGrasp(*it->second));
            }
            break;
          case storage::ChangeKind::kToken:
          case storage::ChangeKind::kSetting:
            // Not the learners': the token registry follows the tokens
            // itself, and the settings that shape answers are checked at
            // Open.
            break;
        }
        SetApplied(c.id);
      }
    }
    if (batch.changes.size() < kBatch) return OkStatus();
  }
}

bool KnowledgeService::WaitForChange(int64_t change,
                                     std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(applied_mu_);
  return applied_cv_.wait_for(lock, timeout,
                              [&] { return applied_.load() >= change; });
}

StatusOr<TeachViewResult> KnowledgeService::TeachView(
    const std::string& category, const perception::PointCloud& cloud,
    const std::string& frame, bool correction, const std::string& actor) {
  CheckName(category, "TeachView");
  ASSIGN_OR_RETURN(perception::GoodDescriptor d,
                   Named(ObjectGood(cloud, options_.good), kCloudInput));
  storage::NewView view;
  view.category = category;
  view.cloud = cloud;
  view.descriptor = d.histogram;
  view.points_used = d.points_used;
  view.frame = frame;
  view.correction = correction;

  std::lock_guard<std::mutex> write(write_mu_);
  ASSIGN_OR_RETURN(storage::AddViewResult added, store_->AddView(view, actor));
  TeachViewResult r;
  r.change = store_->LastCommittedChange();
  // Committed: a failure to read it back is the next CatchUp's to mend.
  (void)CatchUpLocked();
  {
    std::shared_lock<WriterPreferringSharedMutex> lock(mu_);
    r.category_views = categories_.ViewCount(category);
  }
  r.view_id = added.view_id;
  r.category = category;
  r.correction = correction;
  r.created_category = added.created_category;
  return r;
}

StatusOr<Recognition> KnowledgeService::Recognize(
    const perception::PointCloud& cloud, const std::string& frame,
    const Eigen::Vector3d& table_normal, int top) const {
  ASSIGN_OR_RETURN(perception::GoodDescriptor d,
                   Named(ObjectGood(cloud, options_.good), kCloudInput));
  ASSIGN_OR_RETURN(
      perception::GoodDescriptor t,
      Named(perception::ComputeTableGood(cloud, table_normal, options_.good),
            kCloudInput));
  Recognition r;
  r.frame = frame;
  r.box_center = d.box_center;
  r.box_dimensions = d.box_dimensions;
  r.points = cloud.size();
  std::shared_lock<WriterPreferringSharedMutex> lock(mu_);
  if (categories_.TotalViews() == 0) {
    r.reason = "no category has been taught yet";
  } else {
    ASSIGN_OR_RETURN(models::CategoryAnswer c,
                     categories_.Classify({d.histogram, d.points_used, {}}));
    r.category = std::move(c.category);
    r.known = c.known;
    r.nearest = std::move(c.nearest);
    r.confidence = c.confidence;
    r.novelty = c.novelty;
    const size_t n = std::min(c.scores.size(), static_cast<size_t>(top));
    c.scores.resize(n);
    r.scores = std::move(c.scores);
  }
  if (affordances_.size() > 0) {
    ASSIGN_OR_RETURN(models::AffordanceAnswer a,
                     affordances_.Recognize(t.histogram));
    r.affordance = ToResult(a);
  }
  return r;
}

CategoryCounts KnowledgeService::ListCategories() const {
  std::shared_lock<WriterPreferringSharedMutex> lock(mu_);
  CategoryCounts list;
  for (const std::string& name : categories_.Categories()) {
    auto it = corrections_.find(name);
    list.categories.push_back({name, categories_.ViewCount(name),
                               it == corrections_.end() ? 0u : it->second});
  }
  list.total_views = categories_.TotalViews();
  return list;
}

StatusOr<CategoryDetail> KnowledgeService::GetCategory(
    const std::string& name) const {
  CheckName(name, "GetCategory");
  ASSIGN_OR_RETURN(std::vector<storage::ViewRecord> views,
                   store_->LoadViews(/*with_clouds=*/false, name));
  if (views.empty()) return NotFoundError("no category named '" + name + "'");
  CategoryDetail out;
  out.name = name;
  for (const storage::ViewRecord& v : views) out.corrections += v.correction;
  out.views = std::move(views);
  return out;
}

StatusOr<ViewPage> KnowledgeService::CategoryViews(const std::string& name,
                                                   size_t limit,
                                                   size_t max_points) const {
  CheckName(name, "CategoryViews");
  KS_CHECK(limit > 0 && max_points > 0) << "CategoryViews: zero limit";
  ASSIGN_OR_RETURN(storage::NewestViews page,
                   store_->LoadNewestViews(name, limit));
  if (page.total == 0) {
    return NotFoundError("no category named '" + name + "'");
  }
  ViewPage out;
  out.name = name;
  out.views = page.total;
  for (storage::ViewRecord& v : page.views) {
    const size_t n = v.cloud.size();
    const size_t keep = std::min(n, max_points);
    perception::PointCloud thinned;
    thinned.points.reserve(keep);
    for (size_t k = 0; k < keep; ++k) {
      // Evenly spaced indices: a thinned copy that keeps the shape.
      thinned.points.push_back(v.cloud.points[k * n / keep]);
    }
    v.cloud = std::move(thinned);
    v.point_count = n;
    out.newest.push_back(std::move(v));
  }
  return out;
}

StatusOr<AuditPage> KnowledgeService::Audit(std::optional<int64_t> before,
                                            size_t limit) const {
  KS_CHECK(limit > 0) << "Audit: zero limit";
  AuditPage out;
  ASSIGN_OR_RETURN(out.entries, store_->LoadAuditNewest(before, limit));
  if (out.entries.size() == limit && out.entries.back().id > 1) {
    out.next_before = out.entries.back().id;
  }
  return out;
}

StatusOr<CategoryDeletion> KnowledgeService::DeleteCategory(
    const std::string& name, const std::string& actor) {
  CheckName(name, "DeleteCategory");
  std::lock_guard<std::mutex> write(write_mu_);
  CategoryDeletion r;
  ASSIGN_OR_RETURN(r.views_removed, store_->DeleteCategory(name, actor));
  r.change = store_->LastCommittedChange();
  (void)CatchUpLocked();
  return r;
}

StatusOr<AffordanceTeachResult> KnowledgeService::TeachAffordance(
    const std::string& affordance, const perception::PointCloud& cloud,
    const std::string& frame, const Eigen::Vector3d& table_normal,
    const std::string& actor) {
  CheckAffordance(affordance, "TeachAffordance");
  ASSIGN_OR_RETURN(
      perception::GoodDescriptor t,
      Named(perception::ComputeTableGood(cloud, table_normal, options_.good),
            kCloudInput));
  storage::NewAffordanceInstance instance;
  instance.affordance = affordance;
  instance.cloud = cloud;
  instance.table_normal = table_normal;
  instance.descriptor = t.histogram;
  instance.frame = frame;

  std::lock_guard<std::mutex> write(write_mu_);
  ASSIGN_OR_RETURN(const int64_t id,
                   store_->AddAffordanceInstance(instance, actor));
  AffordanceTeachResult r;
  r.change = store_->LastCommittedChange();
  (void)CatchUpLocked();
  {
    std::shared_lock<WriterPreferringSharedMutex> lock(mu_);
    for (const auto& [name, count] : affordances_.Affordances()) {
      if (name == affordance) r.affordance_instances = count;
    }
  }
  r.instance_id = id;
  r.affordance = affordance;
  return r;
}

AffordanceCounts KnowledgeService::ListAffordances() const {
  std::shared_lock<WriterPreferringSharedMutex> lock(mu_);
  std::map<std::string, size_t> templates_of;
  for (const auto& [id, t] : grasps_.List()) ++templates_of[t.affordance];
  AffordanceCounts out;
  for (const auto& [name, count] : affordances_.Affordances()) {
    out.affordances.push_back({name, count, templates_of[name]});
  }
  out.instances = affordances_.size();
  out.unknown_rule = affordances_.params().unknown_rule;
  out.unknown_threshold = affordances_.current_threshold();
  return out;
}

StatusOr<GraspTeachResult> KnowledgeService::TeachGrasp(
    const std::string& affordance, const perception::PointCloud& cloud,
    const std::string& frame, const Eigen::Vector3d& table_normal,
    const perception::Pose& X_WG, const std::string& actor) {
  CheckName(affordance, "TeachGrasp");
  // The template is rebuilt from the stored cloud at every start: build it
  // from that cloud now, so that what is accepted is what is rebuilt.
  const perception::PointCloud stored = storage::AsStored(cloud);
  ASSIGN_OR_RETURN(models::GraspTemplate t,
                   Named(MakeTemplate(stored, table_normal, X_WG, affordance,
                                      options_.grasp),
                         kPoseInput));
  ASSIGN_OR_RETURN(perception::GoodDescriptor frame_good,
                   Named(perception::ComputeTableGood(stored, table_normal,
                                                      options_.grasp.good),
                         kCloudInput));
  Eigen::Isometry3d X_TW = Eigen::Isometry3d::Identity();
  X_TW.matrix() = frame_good.transform;
  const Eigen::Vector3d key_point_W =
      X_TW.inverse(Eigen::Isometry) * t.key_point_T;

  storage::NewGraspTemplate grasp;
  grasp.affordance = affordance;
  grasp.cloud = stored;
  grasp.table_normal = table_normal;
  grasp.p_WG = X_WG.position;
  grasp.R_WG = X_WG.orientation;
  grasp.frame = frame;

  GraspTeachResult r;
  r.affordance = affordance;
  r.key_point_W = key_point_W;
  r.radius = t.radius;
  std::lock_guard<std::mutex> write(write_mu_);
  ASSIGN_OR_RETURN(r.template_id, store_->AddGraspTemplate(grasp, actor));
  r.change = store_->LastCommittedChange();
  (void)CatchUpLocked();
  return r;
}

StatusOr<std::vector<storage::GraspRecord>> KnowledgeService::ListGrasps()
    const {
  return store_->LoadGraspTemplates(/*with_clouds=*/false);
}

StatusOr<GraspPlanResult> KnowledgeService::PlanGrasp(
    const perception::PointCloud& cloud, const std::string& frame,
    const Eigen::Vector3d& table_normal,
    const std::optional<std::string>& affordance,
    const std::optional<models::Workspace>& workspace) const {
  if (affordance) CheckName(*affordance, "PlanGrasp");
  ASSIGN_OR_RETURN(
      perception::GoodDescriptor t,
      Named(perception::ComputeTableGood(cloud, table_normal, options_.good),
            kCloudInput));
  GraspPlanResult r;
  r.frame = frame;
  std::shared_lock<WriterPreferringSharedMutex> lock(mu_);
  if (affordance) {
    r.affordance.name = *affordance;
    r.affordance.known = true;
  } else if (affordances_.size() > 0) {
    ASSIGN_OR_RETURN(models::AffordanceAnswer a,
                     affordances_.Recognize(t.histogram));
    r.affordance = ToResult(a);
  }
  StatusOr<models::GraspPlan> plan = grasps_.Plan(
      cloud, table_normal, r.affordance.name, workspace, options_.grasp);
  if (!plan.ok()) return plan.status().WithContext(kCloudInput);
  r.found = plan->found;
  r.reason = plan->reason;
  if (!r.found && r.reason.empty()) r.reason = "no grasp found";
  if (plan->found) {
    r.grasp = std::move(plan->best);
    r.alternatives = std::move(plan->alternatives);
  }
  return r;
}

StatusOr<KnowledgeExport> KnowledgeService::Export() const {
  KnowledgeExport out;
  // One point in time, read and decoded without holding up teaches: they
  // commit meanwhile and are not in this export.
  StatusOr<storage::KnowledgeContents> contents = store_->LoadContents();
  if (contents.ok()) {
    out.views = std::move(contents->views);
    out.instances = std::move(contents->affordance_instances);
    out.grasps = std::move(contents->grasp_templates);
  } else if (contents.status().code() == StatusCode::kUnimplemented) {
    // A store that cannot read a point in time: writes wait meanwhile.
    std::lock_guard<std::mutex> write(write_mu_);
    ASSIGN_OR_RETURN(out.views, store_->LoadViews(/*with_clouds=*/true));
    ASSIGN_OR_RETURN(out.instances,
                     store_->LoadAffordanceInstances(/*with_clouds=*/true));
    ASSIGN_OR_RETURN(out.grasps,
                     store_->LoadGraspTemplates(/*with_clouds=*/true));
  } else {
    return contents.status();
  }
  out.good = options_.good;
  out.exported_at = UtcNowIso8601();
  return out;
}

Status KnowledgeService::PrepareImport(storage::NewView view,
                                       PendingImport* import) const {
  CheckName(view.category, "PrepareImport");
  ASSIGN_OR_RETURN(perception::GoodDescriptor d,
                   ObjectGood(view.cloud, options_.good));
  view.descriptor = std::move(d.histogram);
  view.points_used = d.points_used;
  import->batch_.views.push_back(std::move(view));
  return OkStatus();
}

Status KnowledgeService::PrepareImport(storage::NewAffordanceInstance instance,
                                       PendingImport* import) const {
  CheckAffordance(instance.affordance, "PrepareImport");
  ASSIGN_OR_RETURN(perception::GoodDescriptor t,
                   perception::ComputeTableGood(
                       instance.cloud, instance.table_normal, options_.good));
  instance.descriptor = std::move(t.histogram);
  import->batch_.affordance_instances.push_back(std::move(instance));
  return OkStatus();
}

Status KnowledgeService::PrepareImport(storage::NewGraspTemplate grasp,
                                       PendingImport* import) const {
  CheckName(grasp.affordance, "PrepareImport");
  perception::Pose X_WG;
  X_WG.position = grasp.p_WG;
  X_WG.orientation = grasp.R_WG;
  // Made to be refused here, as when it is taught; the learners make it
  // again from the stored row.
  RETURN_IF_ERROR(MakeTemplate(grasp.cloud, grasp.table_normal, X_WG,
                               grasp.affordance, options_.grasp)
                      .status());
  import->batch_.grasp_templates.push_back(std::move(grasp));
  return OkStatus();
}

StatusOr<ImportCounts> KnowledgeService::CommitImport(
    PendingImport import, const std::string& actor) {
  const storage::ImportBatch& batch = import.batch_;
  std::lock_guard<std::mutex> write(write_mu_);
  std::set<std::string> new_categories;
  {
    std::shared_lock<WriterPreferringSharedMutex> lock(mu_);
    for (const storage::NewView& v : batch.views) {
      if (categories_.ViewCount(v.category) == 0) {
        new_categories.insert(v.category);
      }
    }
  }
  ASSIGN_OR_RETURN(storage::ImportIds ids, store_->Import(batch, actor));
  (void)ids;
  ImportCounts r{batch.views.size(), new_categories.size(),
                 batch.affordance_instances.size(),
                 batch.grasp_templates.size()};
  if (r.views + r.affordance_instances + r.grasp_templates > 0) {
    r.change = store_->LastCommittedChange();
  }
  (void)CatchUpLocked();
  return r;
}

KnowledgeSummary KnowledgeService::Summary() const {
  std::shared_lock<WriterPreferringSharedMutex> lock(mu_);
  KnowledgeSummary s;
  s.categories = categories_.Categories().size();
  s.views = categories_.TotalViews();
  s.corrections = total_corrections_;
  s.affordance_instances = affordances_.size();
  s.grasp_templates = grasps_.size();
  return s;
}

}  // namespace engram::server
