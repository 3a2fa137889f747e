#include "tests/testing/scene_sequences.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>

#include "common/check.h"
#include "common/random.h"
#include "tools/datagen/depth_camera.h"
#include "tools/datagen/household.h"
#include "tools/datagen/mesh.h"
#include "tools/datagen/ray_caster.h"

namespace engram::testing {
namespace {

using datagen::ObjectModel;

struct Placed {
  int name = 0;
  ObjectModel model;
  Eigen::Matrix3d R_TO0 = Eigen::Matrix3d::Identity();  // resting pose
  double yaw_deg = 0;
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();
  double radius = 0.05;
};

constexpr double kTableX = 1.0, kTableY = 0.7;

bool Free(const std::vector<Placed>& placed,
          const std::vector<Eigen::Vector2d>& removed, const Placed& p,
          const Eigen::Vector2d& xy) {
  if (std::abs(xy.x()) > kTableX / 2 - p.radius - 0.05 ||
      std::abs(xy.y()) > kTableY / 2 - p.radius - 0.05) {
    return false;
  }
  for (const Placed& o : placed) {
    if (o.name != p.name && (o.xy - xy).norm() < o.radius + p.radius + 0.06) {
      return false;
    }
  }
  for (const Eigen::Vector2d& r : removed) {
    if ((r - xy).norm() < 0.2) return false;
  }
  return true;
}

Eigen::Isometry3d PoseOf(const Placed& p) {
  const Eigen::Matrix3d R =
      datagen::AxisAngle(Eigen::Vector3d::UnitZ(), p.yaw_deg) * p.R_TO0;
  Eigen::Isometry3d X_TO = datagen::RestingPose(p.model.mesh, R);
  X_TO.translation() += Eigen::Vector3d(p.xy.x(), p.xy.y(), 0);
  return X_TO;
}

}  // namespace

StatusOr<std::vector<SceneFrame>> GenerateSceneSequence(
    const SceneSequenceParams& params) {
  Rng rng(params.seed);
  std::vector<Placed> placed;
  std::vector<Eigen::Vector2d> removed;
  int next_name = 1;
  auto add = [&]() -> Status {
    const std::string& category =
        params.categories[rng.Below(params.categories.size())];
    Placed p;
    p.name = next_name;
    ASSIGN_OR_RETURN(p.model, datagen::MakeHouseholdObject(category, rng));
    p.R_TO0 = p.model.poses.front().R_TO;
    const Eigen::AlignedBox3d b = datagen::Bounds(datagen::Transformed(
        p.model.mesh, datagen::RestingPose(p.model.mesh, p.R_TO0)));
    p.radius = 0.5 * std::hypot(b.sizes().x(), b.sizes().y());
    p.yaw_deg = rng.Uniform(0, 360);
    for (int attempt = 0; attempt < 200; ++attempt) {
      const Eigen::Vector2d xy(rng.Uniform(-0.4, 0.4),
                               rng.Uniform(-0.25, 0.25));
      if (Free(placed, removed, p, xy)) {
        p.xy = xy;
        placed.push_back(std::move(p));
        ++next_name;
        return OkStatus();
      }
    }
    return OkStatus();  // no room: the sequence goes on without it
  };
  for (int i = 0; i < params.initial_objects; ++i) RETURN_IF_ERROR(add());

  const datagen::DepthCameraParams camera;
  const double elevation = 50.0 * M_PI / 180.0, distance = 1.1;
  const Eigen::Isometry3d X_TC =
      datagen::LookAt(Eigen::Vector3d(0, -distance * std::cos(elevation),
                                      distance * std::sin(elevation)),
                      Eigen::Vector3d(0, 0, 0.05));
  const Eigen::Isometry3d X_CT = X_TC.inverse();

  std::vector<SceneFrame> frames;
  for (int f = 0; f < params.frames; ++f) {
    if (f > 0) {
      for (Placed& p : placed) {
        for (int attempt = 0; attempt < 20; ++attempt) {
          const double step = rng.Uniform(0, params.max_step);
          const double dir = rng.Uniform(0, 2 * M_PI);
          const Eigen::Vector2d xy =
              p.xy + step * Eigen::Vector2d(std::cos(dir), std::sin(dir));
          if (Free(placed, {}, p, xy)) {
            p.xy = xy;
            break;
          }
        }
        p.yaw_deg += rng.Uniform(-params.max_turn_deg, params.max_turn_deg);
      }
    }
    if (std::count(params.remove_at.begin(), params.remove_at.end(), f) &&
        !placed.empty()) {
      const size_t k = rng.Below(placed.size());
      removed.push_back(placed[k].xy);
      placed.erase(placed.begin() + static_cast<long>(k));
    }
    if (std::count(params.add_at.begin(), params.add_at.end(), f)) {
      RETURN_IF_ERROR(add());
    }
    ASSIGN_OR_RETURN(auto caster, datagen::RayCaster::Create());
    RETURN_IF_ERROR(caster->AddMesh(
        datagen::Transformed(
            datagen::BoxMesh({kTableX, kTableY, 0.03}),
            Eigen::Isometry3d(Eigen::Translation3d(0, 0, -0.03))),
        0));
    for (size_t k = 0; k < placed.size(); ++k) {
      RETURN_IF_ERROR(caster->AddMesh(
          datagen::Transformed(placed[k].model.mesh, PoseOf(placed[k])),
          static_cast<uint32_t>(placed[k].name)));
    }
    RETURN_IF_ERROR(caster->Commit());
    const datagen::DepthFrame depth =
        datagen::RenderDepth(*caster, X_TC, camera, rng);
    SceneFrame frame;
    frame.cloud = datagen::ToOrganizedCloud(depth, camera);
    frame.cloud.labels.assign(frame.cloud.size(), 0);
    for (size_t i = 0; i < frame.cloud.size(); ++i) {
      const uint32_t id = depth.mesh_id[i];
      if (id != datagen::DepthFrame::kNoMesh && id != 0 &&
          perception::IsFinite(frame.cloud.points[i])) {
        frame.cloud.labels[i] = id;
      }
    }
    frame.dropped = params.drop_every > 0 && f >= params.drop_offset &&
                    (f - params.drop_offset) % params.drop_every == 0;
    for (const Placed& p : placed) {
      frame.objects.push_back(p.name);
      frame.categories.push_back(p.model.category);
    }
    frame.table_normal = X_CT.linear().col(2);
    frame.X_TC = X_TC;
    frames.push_back(std::move(frame));
  }
  return frames;
}

int MajorityObject(const SceneFrame& frame,
                   const std::vector<int64_t>& indices) {
  std::map<uint32_t, size_t> counts;
  for (int64_t i : indices) {
    if (i >= 0 && static_cast<size_t>(i) < frame.cloud.labels.size()) {
      ++counts[frame.cloud.labels[static_cast<size_t>(i)]];
    }
  }
  uint32_t best = 0;
  size_t best_count = 0;
  for (const auto& [label, count] : counts) {
    if (count > best_count) {
      best = label;
      best_count = count;
    }
  }
  return static_cast<int>(best);
}

SceneSequenceParams StillScene(uint64_t seed, int frames, int objects) {
  SceneSequenceParams p;
  p.seed = seed;
  p.frames = frames;
  p.initial_objects = objects;
  p.drop_every = 0;
  p.remove_at = {};
  p.add_at = {};
  return p;
}

const std::vector<SceneFrame>& StillSceneFrames(uint64_t seed) {
  static std::mutex mu;
  static auto* made = new std::map<uint64_t, std::vector<SceneFrame>>();
  std::lock_guard<std::mutex> lock(mu);
  auto it = made->find(seed);
  if (it == made->end()) {
    StatusOr<std::vector<SceneFrame>> f =
        GenerateSceneSequence(StillScene(seed));
    KS_CHECK(f.ok()) << f.status().ToString();
    it = made->emplace(seed, *std::move(f)).first;
  }
  return it->second;
}

}  // namespace engram::testing
