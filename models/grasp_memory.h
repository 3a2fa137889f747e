// GraspMemory: grasp templates learned by kinesthetic teaching and
// transferred to new objects (Shafii et al. 2016 as used by Kasaei et al.
// ICRA 2019; docs/design.md section 6, docs/models.md).
//
// Teaching: the end-effector pose X_WG shown by the teacher defines a grasp
// line (through the end-effector centre along its approach axis); the key
// point is the object point nearest to that line among the points whose
// surface faces the arm. Its features are the spin image there and the
// radius feature (distance from the key point to the object's box centre).
// The template keeps them with the key point and X_TG, the end-effector pose
// in the object's table frame T (table-frame GOOD's frame), so it does not
// depend on where the object stood.
//
// Planning: the templates of the recognised affordance are matched against
// candidate key points of the target by Mahalanobis distance on
// [spin image, radius], with a diagonal covariance shrunk towards a scaled
// identity (docs/models.md); each match re-anchors the template's pose at the
// matched point in the target's table frame and brings it into the
// request's frame; an optional workspace filters unreachable poses. No
// template, or an Unknown affordance, is a normal answer (found = false with
// a reason), never an error.
//
// MakeGraspTemplate is pure and thread-safe. GraspMemory is
// thread-compatible: const methods may run concurrently; Add and Remove need
// exclusive access.
#ifndef ENGRAM_MODELS_GRASP_MEMORY_H_
#define ENGRAM_MODELS_GRASP_MEMORY_H_

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/status.h"
#include "perception/good.h"
#include "perception/point_cloud.h"
#include "perception/pose.h"
#include "perception/spin_image.h"

namespace engram::models {

/// Which templates a plan draws on.
enum class GraspSelection {
  /// Those of the recognised affordance (the paper's approach).
  kByAffordance,
  /// Every stored template, whatever its affordance (the "without affordance
  /// recognition" baseline of the paper's grasp experiment).
  kAllTemplates,
  /// Those taught on the stored view most similar to the target (Euclidean
  /// on table-frame GOOD; Shafii et al. 2016).
  kMostSimilarView,
};

/// "by_affordance", "all_templates", "most_similar_view".
std::string_view GraspSelectionName(GraspSelection selection);
StatusOr<GraspSelection> ParseGraspSelection(std::string_view name);

/// The fingers, for the table check of Plan: G's origin is the tool centre
/// point, z_G the approach axis, y_G the closing axis. The defaults are a
/// Robotiq 2F-85 (the gripper of the grasp benchmark, docs/grasp_bench.md).
struct FingerGeometry {
  /// From the tool centre point to the fingertips along z_G, metres.
  double fingertip_depth = 0.015;
  /// Finger length along z_G (from the tips back to the palm), metres.
  double finger_length = 0.055;
  /// Half the fingers' width along x_G, metres.
  double half_width = 0.011;
  /// Half the distance between the fingers' outer faces when open, along
  /// y_G, metres.
  double half_span = 0.0525;
};

struct GraspParams {
  /// Spin images: width 8 (153 values), support 0.09 m (the paper's).
  perception::SpinImageParams spin_image;
  /// Radius of the normals' PCA, metres (the paper's 0.03 m).
  double normal_radius = 0.03;
  /// The table-frame GOOD that defines the object frame T.
  perception::GoodParams good;
  /// The end-effector's approach axis in its own frame G (unit).
  Eigen::Vector3d approach_axis_G = Eigen::Vector3d::UnitZ();
  /// Teach: the key point must lie within this distance of the grasp line,
  /// metres; otherwise the pose does not point at the object.
  double max_line_distance = 0.03;
  /// Teach: points whose spin images estimate the per-feature variance.
  int variance_samples = 128;
  /// Plan: spacing of the coarse candidate key points, metres.
  double candidate_spacing = 0.01;
  /// Plan: every point within this distance of one of the `refine_count`
  /// best coarse matches, or of any template's best coarse match, is tried
  /// as well, metres.
  double refine_radius = 0.012;
  int refine_count = 3;
  /// Plan: shrinkage weight lambda of the covariance towards a scaled
  /// identity, in [0, 1] (0.5 measured best of 0, 0.2, 0.5, 1 by
  /// BM_GraspTransferStudy; docs/models.md), and the floor added to every
  /// variance.
  double covariance_shrinkage = 0.5;
  double covariance_floor = 1e-8;
  /// Plan: a candidate's normal must make an angle with the table normal
  /// within this of the template key point's, radians (spin images cannot
  /// tell a side from a top).
  double max_elevation_difference = 0.5235987755982988;  // 30 degrees
  /// Plan: turn the transferred pose about the table normal so that the
  /// template's key-point normal lines up with the candidate's (spin images
  /// are blind to rotation about the normal; this also fixes grasps on
  /// objects whose table frame is ambiguous, like an upright cylinder).
  /// Only when both normals are at least 20 degrees from vertical.
  bool align_about_table_normal = true;
  /// Plan: how many ranked alternatives to return besides the best, and how
  /// far apart (metres, between key points) two returned grasps must be.
  int max_alternatives = 4;
  double alternative_separation = 0.01;
  GraspSelection selection = GraspSelection::kByAffordance;
  /// Where the sensor that took the view was, in the request's frame W
  /// (the origin for a cloud in the sensor's own frame). When set, normals
  /// point towards it: every surface the sensor sees faces it, so the rim
  /// and the inside of a bowl face a downward approach and get key points.
  /// When unset (a request that does not say where its sensor was), they
  /// point away from the view's centroid: outward on convex objects, but
  /// inward on the inside of a container (docs/models.md). Teach and plan
  /// must use the same rule: the spin images depend on the normals' signs.
  std::optional<Eigen::Vector3d> viewpoint;
  /// Plan: the table plane is taken to pass through the object's lowest
  /// point along the table normal (the object stands on it). A transferred
  /// pose whose open fingers (`fingers`) would reach below that plane plus
  /// `table_clearance` is first moved back along its approach axis, by at
  /// most `max_table_backoff` metres, when the approach points downwards
  /// (at least 30 degrees below horizontal); otherwise, or if that is not
  /// enough, it is dropped and the next match is tried. Off when
  /// `check_table` is false.
  bool check_table = true;
  FingerGeometry fingers;
  double table_clearance = 0.002;
  double max_table_backoff = 0.02;
};

/// OK, or InvalidArgument naming the first bad field.
Status ValidateParams(const GraspParams& params);

/// A taught grasp, as plain data for storage. T is the taught object's table
/// frame (table-frame GOOD's frame, see perception/good.h), G the end
/// effector.
struct GraspTemplate {
  std::string affordance;
  /// The spin image at the key point (SpinImageSize values, 153 by default).
  std::vector<float> spin_image;
  /// Distance from the key point to the object's box centre, metres.
  double radius = 0.0;
  /// p_TK: the key point, and its outward unit normal, in T.
  Eigen::Vector3d key_point_T = Eigen::Vector3d::Zero();
  Eigen::Vector3d key_normal_T = Eigen::Vector3d::UnitZ();
  /// X_TG: the end-effector pose in T.
  perception::Pose X_TG;
  /// Per-feature variance of [spin image..., radius] over sampled points of
  /// the taught view: the scale of each feature for the Mahalanobis
  /// distance (SpinImageSize + 1 values).
  std::vector<double> feature_variance;
  /// Table-frame GOOD of the taught view (for kMostSimilarView).
  std::vector<float> view_descriptor;
  /// The spin-image parameters it was made with; Plan uses them.
  int spin_image_width = 8;
  double support_length = 0.09;
};

/// OK if the template is self-consistent (sizes, finite values, unit
/// quaternion and normal, non-empty affordance); InvalidArgument naming the
/// field otherwise. Storage maps it to DataLoss when decoding.
Status ValidateTemplate(const GraspTemplate& t);

/// Builds the template of a taught grasp. `object` is the object's cloud in
/// the request's frame W, `table_normal` the table's up direction in W,
/// `X_WG` the end-effector pose in W. InvalidArgument for an empty
/// affordance, a bad pose, normal or params, or a cloud table-frame GOOD
/// rejects; FailedPrecondition when no point facing the arm lies within
/// max_line_distance of the grasp line (the message gives the distance of
/// the nearest one). Pure.
StatusOr<GraspTemplate> MakeGraspTemplate(const perception::PointCloud& object,
                                          const Eigen::Vector3d& table_normal,
                                          const perception::Pose& X_WG,
                                          const std::string& affordance,
                                          const GraspParams& params = {});

/// A teach-grasp request as one value (the same inputs as the function
/// above).
struct GraspTeachRequest {
  /// The object's cloud in the request's frame W.
  perception::PointCloud object;
  /// The table's up direction in W.
  Eigen::Vector3d table_normal = Eigen::Vector3d::UnitZ();
  /// The end-effector pose shown by the teacher, in W.
  perception::Pose X_WG;
  std::string affordance;
};

/// MakeGraspTemplate(request.object, request.table_normal, request.X_WG,
/// request.affordance, params).
StatusOr<GraspTemplate> MakeGraspTemplate(const GraspTeachRequest& request,
                                          const GraspParams& params = {});

/// Where the end effector can go, in the request's frame W. Both parts are
/// optional; a pose is reachable when it satisfies every part given.
struct Workspace {
  /// Sphere of reach around the arm's base.
  std::optional<Eigen::Vector3d> base_position;
  double max_reach = 0.0;
  /// Axis-aligned box, when both corners are set.
  std::optional<Eigen::Vector3d> box_min;
  std::optional<Eigen::Vector3d> box_max;

  /// Whether the end-effector position p_W is reachable.
  bool Contains(const Eigen::Vector3d& p_W) const;
};

/// OK, or InvalidArgument naming the field (non-finite values, negative
/// reach, only one box corner, or min > max).
Status ValidateWorkspace(const Workspace& workspace);

struct GraspCandidate {
  /// The end-effector pose to command, in the request's frame W.
  perception::Pose X_WG;
  /// The matched key point on the target, in W.
  Eigen::Vector3d key_point_W = Eigen::Vector3d::Zero();
  int64_t template_id = -1;
  /// Mahalanobis distance between the template's features and the key
  /// point's: lower is better.
  double score = 0.0;
};

struct GraspPlan {
  bool found = false;
  /// Why nothing was found; empty when found.
  std::string reason;
  /// The templates' affordance used (the recognised one, or "*" for
  /// kAllTemplates, or the most similar view's).
  std::string affordance;
  GraspCandidate best;
  /// Further reachable grasps, score ascending, at distinct key points.
  std::vector<GraspCandidate> alternatives;
  /// Templates tried, candidate key points scored, matches dropped as
  /// outside the workspace, matches dropped because the fingers would go
  /// below the table, and returned poses moved back to clear it.
  size_t templates_used = 0;
  size_t candidates_scored = 0;
  size_t unreachable = 0;
  size_t below_table = 0;
  size_t backed_off = 0;
};

class GraspMemory {
 public:
  GraspMemory() = default;

  /// InvalidArgument if ValidateTemplate fails; AlreadyExists if the id is
  /// in use.
  Status Add(int64_t template_id, GraspTemplate t);
  /// NotFound if the id is unknown.
  Status Remove(int64_t template_id);
  /// Every template, by id.
  std::vector<std::pair<int64_t, GraspTemplate>> List() const;
  size_t size() const { return templates_.size(); }

  /// Plans a grasp on `object` (cloud in the request's frame W, with the
  /// table's up direction `table_normal` in W). `affordance` is what the
  /// affordance memory recognised (used by kByAffordance). found = false
  /// with a reason, not an error, when the affordance is "Unknown", when no
  /// template fits the selection, or when no match is reachable (in the
  /// workspace, and with the fingers above the table: see
  /// GraspParams::check_table).
  /// InvalidArgument for bad params, normal or workspace, or a cloud
  /// table-frame GOOD rejects.
  StatusOr<GraspPlan> Plan(
      const perception::PointCloud& object, const Eigen::Vector3d& table_normal,
      const std::string& affordance,
      const std::optional<Workspace>& workspace = std::nullopt,
      const GraspParams& params = {}) const;

 private:
  std::map<int64_t, GraspTemplate> templates_;
};

}  // namespace engram::models

#endif  // ENGRAM_MODELS_GRASP_MEMORY_H_
