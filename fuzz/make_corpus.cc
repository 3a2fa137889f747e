// Writes the seed corpus of every fuzz target (fuzz/corpus/<target>/) from
// `engram datagen` output: a few small valid inputs per target, each
// encoding at least once, made with engram's own encoders (PCD, blobs,
// request bodies, the bundle). Run by fuzz/make_corpus.sh; the corpus is
// committed, so this runs only when the formats change.
//
// usage: fuzz_make_corpus VIEWS_DIR SCENE_PCD OUT_DIR
//   VIEWS_DIR  `engram datagen` views (any .pcd below it, sorted by path)
//   SCENE_PCD  one organized scene of `engram datagen --mode scenes`
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

#include "api/base64.h"
#include "api/cloud.h"
#include "api/float_cloud_codec.h"
#include "api/messages.h"
#include "api/scene_messages.h"
#include "perception/cloud_io.h"
#include "server/auth.h"
#include "server/cloud_decode.h"
#include "server/http_request.h"
#include "server/knowledge_bundle.h"
#include "server/knowledge_service.h"
#include "server/wire.h"
#include "server/wire_scene.h"
#include "storage/cloud_blob.h"
#include "storage/sqlite_store.h"

namespace fs = std::filesystem;
using engram::Status;
using engram::StatusOr;
using engram::api::CloudEncoding;
using engram::api::Json;
using engram::perception::PointCloud;

namespace {

[[noreturn]] void Die(const std::string& what) {
  std::cerr << "fuzz_make_corpus: " << what << "\n";
  std::exit(1);
}

template <typename T>
T OrDie(StatusOr<T> value, const std::string& what) {
  if (!value.ok()) Die(what + ": " + value.status().ToString());
  return std::move(*value);
}

void Write(const fs::path& dir, const std::string& name,
           const std::string& bytes) {
  fs::create_directories(dir);
  std::ofstream out(dir / name, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) Die("cannot write " + (dir / name).string());
}

// Every k-th point, at most `max_points` of them (unorganized).
PointCloud Thin(const PointCloud& cloud, size_t max_points) {
  const size_t step = std::max<size_t>(1, cloud.size() / max_points + 1);
  PointCloud out;
  for (size_t i = 0; i < cloud.size(); i += step) {
    out.points.push_back(cloud.points[i]);
    if (cloud.has_colors()) out.colors.push_back(cloud.colors[i]);
  }
  out.width = static_cast<uint32_t>(out.size());
  out.height = 1;
  return out;
}

// Every k-th pixel of an organized cloud in both directions: still
// organized, NaN pixels and labels kept.
PointCloud Decimate(const PointCloud& cloud, uint32_t k) {
  PointCloud out;
  out.width = cloud.width / k;
  out.height = cloud.height / k;
  for (uint32_t r = 0; r < out.height; ++r) {
    for (uint32_t c = 0; c < out.width; ++c) {
      const size_t i = size_t{r} * k * cloud.width + size_t{c} * k;
      out.points.push_back(cloud.points[i]);
      if (cloud.has_colors()) out.colors.push_back(cloud.colors[i]);
      if (cloud.has_labels()) out.labels.push_back(cloud.labels[i]);
    }
  }
  return out;
}

// `engram datagen` renders depth only: colours made from the coordinates,
// so that the seeds carry the rgb fields and encodings too.
PointCloud Colorize(PointCloud cloud) {
  cloud.colors.clear();
  for (const auto& p : cloud.points) {
    auto channel = [](double v) {
      return static_cast<uint8_t>(std::isfinite(v) ? 128 + 120 * std::sin(v)
                                                   : 0);
    };
    cloud.colors.push_back(
        {channel(40 * p.x()), channel(40 * p.y()), channel(40 * p.z())});
  }
  return cloud;
}

std::string Ply(const PointCloud& cloud, bool binary) {
  std::string out = "ply\nformat ";
  out += binary ? "binary_little_endian 1.0\n" : "ascii 1.0\n";
  out += "comment engram fuzz seed\nelement vertex " +
         std::to_string(cloud.size()) +
         "\nproperty float x\nproperty float y\nproperty float z\n";
  if (cloud.has_colors()) {
    out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  }
  out += "end_header\n";
  char buf[96];
  for (size_t i = 0; i < cloud.size(); ++i) {
    const float xyz[3] = {static_cast<float>(cloud.points[i].x()),
                          static_cast<float>(cloud.points[i].y()),
                          static_cast<float>(cloud.points[i].z())};
    if (binary) {
      out.append(reinterpret_cast<const char*>(xyz), sizeof xyz);
      if (cloud.has_colors()) {
        out.append(reinterpret_cast<const char*>(cloud.colors[i].data()), 3);
      }
      continue;
    }
    std::snprintf(buf, sizeof buf, "%.7g %.7g %.7g",
                  static_cast<double>(xyz[0]), static_cast<double>(xyz[1]),
                  static_cast<double>(xyz[2]));
    out += buf;
    if (cloud.has_colors()) {
      for (uint8_t c : cloud.colors[i]) out += " " + std::to_string(c);
    }
    out += "\n";
  }
  return out;
}

// The Washington layout: x y z rgb imX imY, rgb a packed float.
std::string Washington(const PointCloud& cloud, bool colors) {
  std::string out;
  char buf[160];
  for (size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud.points[i];
    if (colors) {
      const float rgb = engram::perception::PackRgb(cloud.colors[i]);
      std::snprintf(buf, sizeof buf, "%.7g %.7g %.7g %.9g %zu %zu\n", p.x(),
                    p.y(), p.z(), static_cast<double>(rgb), 100 + i % 40,
                    80 + i / 40);
    } else {
      std::snprintf(buf, sizeof buf, "%.7g %.7g %.7g\n", p.x(), p.y(), p.z());
    }
    out += buf;
  }
  return out;
}

// A binary PCD with a padding field ("_", COUNT 4): a layout engram's own
// binary reader leaves to PCL's.
std::string PaddedBinaryPcd(const PointCloud& cloud) {
  std::string out =
      "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n"
      "FIELDS x y z _\nSIZE 4 4 4 1\nTYPE F F F U\nCOUNT 1 1 1 4\nWIDTH " +
      std::to_string(cloud.size()) +
      "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
      std::to_string(cloud.size()) + "\nDATA binary\n";
  for (const auto& p : cloud.points) {
    const float xyz[3] = {static_cast<float>(p.x()), static_cast<float>(p.y()),
                          static_cast<float>(p.z())};
    out.append(reinterpret_cast<const char*>(xyz), sizeof xyz);
    out.append(4, '\0');
  }
  return out;
}

// xyz32 (or xyzrgb32) bytes of a cloud, non-finite points kept.
std::string FloatBytes(const PointCloud& cloud, bool rgb) {
  using engram::api::FloatCloudLayout;
  std::string bytes;
  for (size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud.points[i];
    std::array<float, 3> c{0, 0, 0};
    if (cloud.has_colors()) {
      for (size_t k = 0; k < 3; ++k) c[k] = cloud.colors[i][k];
    }
    engram::api::AppendFloatPoint(
        bytes, rgb ? FloatCloudLayout::kXyzRgb : FloatCloudLayout::kXyz,
        {static_cast<float>(p.x()), static_cast<float>(p.y()),
         static_cast<float>(p.z())},
        c);
  }
  return bytes;
}

engram::api::WireCloud Wire(const PointCloud& cloud) {
  return engram::server::ToWireCloud(cloud, "camera");
}

engram::api::WireCloud PcdWire(const PointCloud& cloud,
                               engram::perception::PcdEncoding encoding) {
  engram::api::WireCloud wire;
  wire.frame = "camera";
  wire.encoding = CloudEncoding::kPcd;
  wire.pcd = OrDie(engram::perception::EncodePcd(cloud, encoding), "pcd");
  return wire;
}

Eigen::Vector3d Centroid(const PointCloud& cloud) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : cloud.points) c += p;
  return c / static_cast<double>(cloud.size());
}

// A top-down grasp above the object's centroid, gripper x along +x.
engram::api::WirePose TopGrasp(const PointCloud& cloud) {
  const Eigen::Vector3d c = Centroid(cloud);
  engram::api::WirePose pose;
  pose.position = {c.x(), c.y(), c.z() + 0.12};
  // 180 degrees about x: the gripper's +z (approach) points down.
  pose.orientation = {1, 0, 0, 0};
  return pose;
}

void CloudBodies(const PointCloud& a, const PointCloud& b,
                 const fs::path& dir) {
  using namespace engram::api;
  RecognizeRequest recognize;
  recognize.cloud = Wire(a);
  recognize.table_normal = Vec3{0, 0, 1};
  recognize.top = 3;
  Write(dir, "recognize_points.json",
        ToJson(recognize, CloudEncoding::kPoints).dump());
  TeachViewRequest teach;
  teach.cloud = Wire(b);
  teach.correction = true;
  Write(dir, "teach_view_xyz32.json",
        ToJson(teach, CloudEncoding::kXyz32).dump());
  TeachAffordanceRequest affordance;
  affordance.cloud = Wire(a);
  Write(dir, "teach_affordance_xyzrgb32.json",
        ToJson(affordance, CloudEncoding::kXyzRgb32).dump());
  TeachGraspRequest grasp;
  grasp.cloud = Wire(a);
  grasp.affordance = "handle";
  grasp.pose = TopGrasp(a);
  grasp.table_normal = Vec3{0, 0, 1};
  Write(dir, "teach_grasp_points.json",
        ToJson(grasp, CloudEncoding::kPoints).dump());
  PlanGraspRequest plan;
  plan.cloud = PcdWire(b, engram::perception::PcdEncoding::kBinaryCompressed);
  WireWorkspace ws;
  ws.base = Vec3{0, 0, 0};
  ws.max_reach = 1.2;
  ws.box_min = Vec3{-1, -1, -0.5};
  ws.box_max = Vec3{1, 1, 1.5};
  plan.workspace = ws;
  Write(dir, "plan_grasp_pcd.json", ToJson(plan, CloudEncoding::kPcd).dump());
  PlanGraspRequest plan_ascii;
  plan_ascii.cloud = PcdWire(a, engram::perception::PcdEncoding::kAscii);
  plan_ascii.affordance = "handle";
  Write(dir, "plan_grasp_pcd_ascii.json",
        ToJson(plan_ascii, CloudEncoding::kPcd).dump());
}

void SceneBodies(const PointCloud& scene, const PointCloud& view,
                 const fs::path& dir) {
  using namespace engram::api;
  SceneRequest pcd;
  pcd.cloud.cloud =
      PcdWire(scene, engram::perception::PcdEncoding::kBinaryCompressed);
  pcd.cloud.width = scene.width;
  pcd.cloud.height = scene.height;
  pcd.table_normal = Vec3{0, -0.8, -0.6};
  pcd.include_indices = true;
  Write(dir, "scene_pcd.json", ToJson(pcd, CloudEncoding::kPcd).dump());
  // xyzrgb32 keeps the organized layout with its NaN pixels.
  Json fj = {{"frame", "camera"},
             {"encoding", "xyzrgb32"},
             {"width", scene.width},
             {"height", scene.height},
             {"data", Base64Encode(FloatBytes(scene, true))}};
  WirePose sensor;
  sensor.position = {0, 0, 1.2};
  sensor.orientation = {0.92388, 0, 0, 0.382683};
  Write(dir, "scene_xyzrgb32.json",
        Json({{"cloud", fj}, {"sensor_pose", ToJson(sensor)}}).dump());
  SceneRequest points;
  points.cloud.cloud = Wire(view);
  points.sensor_pose = sensor;
  points.viewpoint = Vec3{0, 0, 0};
  Write(dir, "scene_points.json",
        ToJson(points, CloudEncoding::kPoints).dump());
}

void Bundles(const PointCloud& a, const PointCloud& b, const fs::path& dir) {
  engram::server::KnowledgeExport knowledge;
  knowledge.exported_at = "2026-12-17T00:00:00.000Z";
  engram::storage::ViewRecord v;
  v.category = "mug";
  v.cloud = a;
  v.frame = "camera";
  v.provenance = {"fuzz", "2026-12-17T00:00:00.000Z"};
  knowledge.views.push_back(v);
  v.category = "bowl";
  v.cloud = b;
  v.correction = true;
  knowledge.views.push_back(v);
  engram::storage::AffordanceRecord instance;
  instance.affordance = "handle";
  instance.cloud = a;
  instance.frame = "camera";
  knowledge.instances.push_back(instance);
  engram::storage::GraspRecord grasp;
  grasp.affordance = "handle";
  grasp.cloud = a;
  grasp.frame = "camera";
  const engram::api::WirePose pose = TopGrasp(a);
  grasp.p_WG = {pose.position[0], pose.position[1], pose.position[2]};
  grasp.R_WG = Eigen::Quaterniond(0, 1, 0, 0);
  knowledge.grasps.push_back(grasp);
  Write(dir, "bundle.json",
        engram::server::wire::EncodeBundle(knowledge).dump());
  // The same first view with JSON points and a PCD cloud.
  Json one = engram::server::wire::EncodeBundle(knowledge);
  one["views"][0]["cloud"] =
      engram::api::EncodeCloud(Wire(a), CloudEncoding::kPoints);
  one["views"][1]["cloud"] = engram::api::EncodeCloud(
      PcdWire(b, engram::perception::PcdEncoding::kBinary),
      CloudEncoding::kPcd);
  one["affordance_instances"] = Json::array();
  one["grasp_templates"] = Json::array();
  Write(dir, "bundle_points_pcd.json", one.dump());
  Write(dir, "bundle_empty.json",
        Json({{"format", "engram-knowledge"}, {"version", 1}}).dump());
}

// Every seed decodes as the fuzz target decodes it (the bundle's, against an
// empty knowledge base): the corpus starts from valid inputs of each
// encoding, and the fuzzer's mutations from there.
std::string Read(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

template <typename T>
void MustDecode(const fs::path& path, const StatusOr<T>& decoded) {
  if (!decoded.ok()) {
    Die("seed " + path.string() +
        " does not decode: " + decoded.status().ToString());
  }
}

// The seeds of `dir`, without the reproducers of findings kept beside them.
std::vector<fs::path> Seeds(const fs::path& dir) {
  std::vector<fs::path> seeds;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    bool reproducer = false;
    for (const char* kind : {"crash-", "oom-", "leak-", "timeout-"}) {
      reproducer = reproducer || name.rfind(kind, 0) == 0;
    }
    if (!reproducer) seeds.push_back(e.path());
  }
  return seeds;
}

void CheckSeeds(const fs::path& out) {
  namespace wire = engram::server::wire;
  const engram::api::CloudLimits limits;
  for (const fs::path& seed : Seeds(out / "pcd_fuzz")) {
    MustDecode(seed,
               engram::server::ParseWirePcd(Read(seed), "/cloud", limits));
  }
  for (const fs::path& seed : Seeds(out / "ply_fuzz")) {
    MustDecode(seed, engram::perception::ReadPointCloudFile(seed.string()));
  }
  for (const fs::path& seed : Seeds(out / "washington_fuzz")) {
    MustDecode(seed, engram::perception::ParseWashingtonText(Read(seed)));
  }
  for (const fs::path& seed : Seeds(out / "base64_fuzz")) {
    MustDecode(seed, engram::api::Base64Decode(Read(seed)));
  }
  for (const fs::path& seed : Seeds(out / "cloud_body_fuzz")) {
    const std::string body = Read(seed);
    engram::server::HttpRequest request;
    request.params = {"mug"};
    request.content_type = engram::server::kJsonContentType;
    request.body = body;
    const std::string name = seed.filename().string();
    if (name.rfind("recognize", 0) == 0) {
      MustDecode(seed, wire::DecodeRecognize(request, limits));
    } else if (name.rfind("teach_view", 0) == 0) {
      MustDecode(seed, wire::DecodeTeachView(request, limits));
    } else if (name.rfind("teach_affordance", 0) == 0) {
      MustDecode(seed, wire::DecodeTeachAffordance(request, limits));
    } else if (name.rfind("teach_grasp", 0) == 0) {
      MustDecode(seed, wire::DecodeTeachGrasp(request, limits));
    } else {
      MustDecode(seed, wire::DecodePlanGrasp(request, limits));
    }
  }
  for (const fs::path& seed : Seeds(out / "scene_body_fuzz")) {
    MustDecode(seed, wire::DecodeSceneBody(Read(seed), limits));
  }
  auto store = OrDie(engram::storage::OpenSqliteStore(":memory:"), "store");
  auto service = OrDie(engram::server::KnowledgeService::Open(
                           store.get(), engram::server::ServiceOptions{}),
                       "service");
  for (const fs::path& seed : Seeds(out / "bundle_fuzz")) {
    const Json json = OrDie(engram::api::ParseJson(Read(seed)), "json");
    MustDecode(seed, wire::DecodeBundle(json, limits, *service));
  }
  MustDecode(
      out / "tokens_fuzz/tokens.txt",
      engram::server::ParseTokensFile(Read(out / "tokens_fuzz/tokens.txt")));
  for (const char* name : {"view_rgb.egc", "view_xyz.egc"}) {
    const fs::path path = out / "stored_blob_fuzz" / name;
    MustDecode(path, engram::storage::DecodeCloudBlob(Read(path)));
  }
  MustDecode(out / "stored_blob_fuzz/descriptor.f32",
             engram::storage::DecodeFloatBlob(
                 Read(out / "stored_blob_fuzz/descriptor.f32")));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) Die("usage: fuzz_make_corpus VIEWS_DIR SCENE_PCD OUT_DIR");
  std::vector<fs::path> views;
  for (const auto& e : fs::recursive_directory_iterator(argv[1])) {
    if (e.path().extension() == ".pcd") views.push_back(e.path());
  }
  std::sort(views.begin(), views.end());
  if (views.size() < 2) Die("need two views below " + std::string(argv[1]));
  const PointCloud full =
      OrDie(engram::perception::ReadPointCloudFile(views[0].string()), "view")
          .cloud;
  const PointCloud a = Colorize(Thin(full, 200));
  const PointCloud b = Colorize(Thin(
      OrDie(engram::perception::ReadPointCloudFile(views[1].string()), "view")
          .cloud,
      150));
  engram::perception::CloudReadOptions keep;
  keep.keep_non_finite = true;
  const PointCloud scene = Colorize(Decimate(
      OrDie(engram::perception::ReadPointCloudFile(argv[2], keep), "scene")
          .cloud,
      20));
  const fs::path out = argv[3];
  using engram::perception::PcdEncoding;

  const fs::path pcd = out / "pcd_fuzz";
  Write(pcd, "view_ascii.pcd", OrDie(EncodePcd(a, PcdEncoding::kAscii), "a"));
  Write(pcd, "view_binary.pcd", OrDie(EncodePcd(b, PcdEncoding::kBinary), "b"));
  Write(pcd, "view_binary_compressed.pcd",
        OrDie(EncodePcd(a, PcdEncoding::kBinaryCompressed), "c"));
  Write(pcd, "view_full_binary_compressed.pcd",
        OrDie(EncodePcd(Thin(full, 2000), PcdEncoding::kBinaryCompressed),
              "full"));
  Write(pcd, "scene_organized_binary_compressed.pcd",
        OrDie(EncodePcd(scene, PcdEncoding::kBinaryCompressed), "scene"));
  Write(pcd, "view_padded_binary.pcd", PaddedBinaryPcd(b));

  const fs::path ply = out / "ply_fuzz";
  Write(ply, "view_ascii.ply", Ply(a, false));
  Write(ply, "view_binary.ply", Ply(b, true));

  const fs::path txt = out / "washington_fuzz";
  Write(txt, "view_rgb.txt", Washington(a, true));
  Write(txt, "view_xyz.txt", "# x y z\n" + Washington(b, false));

  const fs::path b64 = out / "base64_fuzz";
  Write(b64, "xyz32.b64", engram::api::Base64Encode(FloatBytes(b, false)));
  Write(b64, "xyzrgb32.b64", engram::api::Base64Encode(FloatBytes(b, true)));
  Write(b64, "one_pad.b64", engram::api::Base64Encode("ab"));
  Write(b64, "two_pad.b64", engram::api::Base64Encode("a"));

  CloudBodies(a, b, out / "cloud_body_fuzz");
  SceneBodies(scene, b, out / "scene_body_fuzz");
  Bundles(a, b, out / "bundle_fuzz");

  Write(out / "tokens_fuzz", "tokens.txt",
        "# name role secret [robots]\n"
        "ops admin egt_0123456789abcdef0123456789abcdef\n"
        "teacher-1 teacher s3cret-teacher-token-1\n"
        "\n"
        "arm-1  robot\tegt_robot_one_secret_0001 arm-1,arm-2\n"
        "viewer reader egt_reader_secret_000001   # read only\n");

  const fs::path blob = out / "stored_blob_fuzz";
  Write(blob, "view_rgb.egc", OrDie(engram::storage::EncodeCloudBlob(a), "a"));
  PointCloud plain = b;
  plain.colors.clear();
  Write(blob, "view_xyz.egc",
        OrDie(engram::storage::EncodeCloudBlob(plain), "b"));
  std::vector<float> descriptor;
  for (int i = 0; i < 75; ++i) {
    descriptor.push_back(static_cast<float>(std::sin(i) * std::sin(i)) / 30);
  }
  Write(blob, "descriptor.f32", engram::storage::EncodeFloatBlob(descriptor));
  CheckSeeds(out);
  return 0;
}
