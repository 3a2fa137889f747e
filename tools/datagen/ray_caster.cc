#include "tools/datagen/ray_caster.h"

#include <embree3/rtcore.h>

#include <cmath>
#include <string>
#include <vector>

namespace engram::datagen {

struct RayCaster::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  bool committed = false;
  // Embree's geometry id -> the caller's mesh id, and its triangle colours
  // (empty for an unpainted mesh).
  std::vector<uint32_t> mesh_ids;
  std::vector<std::vector<perception::Rgb>> colours;

  ~Impl() {
    if (scene != nullptr) rtcReleaseScene(scene);
    if (device != nullptr) rtcReleaseDevice(device);
  }
};

RayCaster::RayCaster(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RayCaster::~RayCaster() = default;

StatusOr<std::unique_ptr<RayCaster>> RayCaster::Create() {
  auto impl = std::make_unique<Impl>();
  // One thread: a deterministic BVH, and no thread pool fighting the other
  // processes on the machine.
  impl->device = rtcNewDevice("threads=1,set_affinity=0");
  if (impl->device == nullptr) {
    return InternalError("embree: rtcNewDevice failed (error " +
                         std::to_string(rtcGetDeviceError(nullptr)) + ")");
  }
  impl->scene = rtcNewScene(impl->device);
  rtcSetSceneBuildQuality(impl->scene, RTC_BUILD_QUALITY_HIGH);
  return std::unique_ptr<RayCaster>(new RayCaster(std::move(impl)));
}

Status RayCaster::AddMesh(const TriangleMesh& mesh, uint32_t mesh_id) {
  if (impl_->committed) {
    return FailedPreconditionError("RayCaster::AddMesh after Commit");
  }
  if (mesh.empty()) return InvalidArgumentError("mesh: no triangles");
  for (const auto& v : mesh.vertices) {
    if (!std::isfinite(v.x()) || !std::isfinite(v.y()) ||
        !std::isfinite(v.z())) {
      return InvalidArgumentError("mesh: non-finite vertex");
    }
  }
  if (mesh.has_colors() && mesh.colors.size() != mesh.triangles.size()) {
    return InvalidArgumentError(
        "mesh: " + std::to_string(mesh.colors.size()) + " colours for " +
        std::to_string(mesh.triangles.size()) + " triangles");
  }
  for (const auto& t : mesh.triangles) {
    for (uint32_t i : t) {
      if (i >= mesh.vertices.size()) {
        return InvalidArgumentError("mesh: triangle index " +
                                    std::to_string(i) + " out of range");
      }
    }
  }
  RTCGeometry geometry =
      rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
      geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
      mesh.vertices.size()));
  auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
      3 * sizeof(unsigned), mesh.triangles.size()));
  if (vertices == nullptr || indices == nullptr) {
    rtcReleaseGeometry(geometry);
    return InternalError("embree: cannot allocate geometry buffers");
  }
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      vertices[3 * i + static_cast<size_t>(k)] =
          static_cast<float>(mesh.vertices[i][k]);
    }
  }
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    for (size_t k = 0; k < 3; ++k) indices[3 * i + k] = mesh.triangles[i][k];
  }
  rtcCommitGeometry(geometry);
  const unsigned id = rtcAttachGeometry(impl_->scene, geometry);
  rtcReleaseGeometry(geometry);
  if (impl_->mesh_ids.size() <= id) {
    impl_->mesh_ids.resize(id + 1);
    impl_->colours.resize(id + 1);
  }
  impl_->mesh_ids[id] = mesh_id;
  impl_->colours[id] = mesh.colors;
  return OkStatus();
}

Status RayCaster::Commit() {
  rtcCommitScene(impl_->scene);
  const RTCError error = rtcGetDeviceError(impl_->device);
  if (error != RTC_ERROR_NONE) {
    return InternalError("embree: rtcCommitScene failed (error " +
                         std::to_string(error) + ")");
  }
  impl_->committed = true;
  return OkStatus();
}

std::optional<RayHit> RayCaster::Cast(const Eigen::Vector3d& origin,
                                      const Eigen::Vector3d& direction,
                                      double t_min, double t_max) const {
  KS_CHECK(impl_->committed) << "RayCaster::Cast before Commit";
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  rh.ray.org_x = static_cast<float>(origin.x());
  rh.ray.org_y = static_cast<float>(origin.y());
  rh.ray.org_z = static_cast<float>(origin.z());
  rh.ray.dir_x = static_cast<float>(direction.x());
  rh.ray.dir_y = static_cast<float>(direction.y());
  rh.ray.dir_z = static_cast<float>(direction.z());
  rh.ray.tnear = static_cast<float>(t_min);
  rh.ray.tfar = static_cast<float>(std::min(t_max, 1e30));
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.flags = 0;
  rh.ray.time = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  RayHit hit;
  hit.t = rh.ray.tfar;
  hit.mesh_id = impl_->mesh_ids[rh.hit.geomID];
  hit.triangle = rh.hit.primID;
  hit.u = rh.hit.u;
  hit.v = rh.hit.v;
  const std::vector<perception::Rgb>& colours = impl_->colours[rh.hit.geomID];
  if (!colours.empty()) hit.colour = colours[rh.hit.primID];
  const Eigen::Vector3d n(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
  const double norm = n.norm();
  if (norm > 0) hit.normal = n / norm;
  return hit;
}

}  // namespace engram::datagen
