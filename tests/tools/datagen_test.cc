// engram_datagen: meshes, the Embree ray caster, the depth camera's noise
// model, the household catalogue, and the dataset writers (byte-for-byte
// determinism, the Washington layout, mOSD scene labels).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "perception/cloud_io.h"
#include "perception/good.h"
#include "tests/testing/shared_data.h"
#include "tests/testing/status_matchers.h"
#include "tests/testing/temp_dir.h"
#include "tools/datagen/dataset.h"
#include "tools/datagen/depth_camera.h"
#include "tools/datagen/household.h"
#include "tools/datagen/mesh.h"
#include "tools/datagen/ray_caster.h"
#include "tools/datagen/ycb.h"

namespace engram::datagen {
namespace {

namespace fs = std::filesystem;
using ::engram::testing::TempDir;
using ::testing::HasSubstr;

// Relative path -> bytes of every file under `root`.
std::map<std::string, std::string> ReadTree(const std::string& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (!e.is_regular_file()) continue;
    std::ifstream in(e.path(), std::ios::binary);
    std::stringstream bytes;
    bytes << in.rdbuf();
    files[fs::relative(e.path(), root).string()] = bytes.str();
  }
  return files;
}

nlohmann::json ReadJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

TEST(MeshTest, PrimitivesHaveTheirBounds) {
  const TriangleMesh box = BoxMesh({0.2, 0.1, 0.3});
  EXPECT_EQ(box.triangles.size(), 12u);
  EXPECT_TRUE(Bounds(box).min().isApprox(Eigen::Vector3d(-0.1, -0.05, 0)));
  EXPECT_TRUE(Bounds(box).max().isApprox(Eigen::Vector3d(0.1, 0.05, 0.3)));
  EXPECT_NEAR(SurfaceArea(box), 2 * (0.02 + 0.06 + 0.03), 1e-12);
  // A closed lathe cylinder approaches 2 pi r h + 2 pi r^2.
  const TriangleMesh cyl =
      Lathe({{0, 0}, {0.05, 0}, {0.05, 0.1}, {0, 0.1}}, 256);
  const double r = 0.05, h = 0.1, pi = 3.14159265358979;
  EXPECT_NEAR(SurfaceArea(cyl), 2 * pi * r * h + 2 * pi * r * r, 1e-4);
  const TriangleMesh ball = EllipsoidMesh({0.1, 0.1, 0.1}, 64, 128);
  EXPECT_NEAR(SurfaceArea(ball), 4 * pi * 0.01, 1e-3);
  const TriangleMesh tube = TubeMesh({{0, 0, 0}, {1, 0, 0}}, {0.1, 0.1}, 8);
  EXPECT_NEAR(Bounds(tube).sizes().x(), 1.0, 1e-12);
}

TEST(RayCasterTest, HitsTheNearestSurfaceAndReportsItsId) {
  auto caster = RayCaster::Create();
  ASSERT_OK(caster);
  ASSERT_OK((*caster)->AddMesh(BoxMesh({1, 1, 1}), 7));
  ASSERT_OK((*caster)->AddMesh(
      Transformed(BoxMesh({1, 1, 1}),
                  Eigen::Isometry3d(Eigen::Translation3d(0, 0, 3))),
      9));
  ASSERT_OK((*caster)->Commit());
  const auto down = (*caster)->Cast({0.1, 0.2, 10}, {0, 0, -1});
  ASSERT_TRUE(down.has_value());
  EXPECT_NEAR(down->t, 6.0, 1e-5);  // the top of the upper box, z = 4
  EXPECT_EQ(down->mesh_id, 9u);
  EXPECT_NEAR(std::abs(down->normal.z()), 1.0, 1e-6);
  const auto up = (*caster)->Cast({0.1, 0.2, -5}, {0, 0, 1});
  ASSERT_TRUE(up.has_value());
  EXPECT_EQ(up->mesh_id, 7u);
  EXPECT_NEAR(up->t, 5.0, 1e-5);
  EXPECT_FALSE((*caster)->Cast({5, 5, 10}, {0, 0, -1}).has_value());
}

TEST(RayCasterTest, RejectsBadMeshes) {
  auto caster = RayCaster::Create();
  ASSERT_OK(caster);
  EXPECT_THAT((*caster)->AddMesh(TriangleMesh{}, 1),
              testing::StatusIs(StatusCode::kInvalidArgument));
  TriangleMesh bad = BoxMesh({1, 1, 1});
  bad.triangles[0][1] = 99;
  EXPECT_THAT((*caster)->AddMesh(bad, 1),
              testing::StatusIs(StatusCode::kInvalidArgument,
                                HasSubstr("out of range")));
  bad = BoxMesh({1, 1, 1});
  bad.vertices[0].x() = std::nan("");
  EXPECT_THAT(
      (*caster)->AddMesh(bad, 1),
      testing::StatusIs(StatusCode::kInvalidArgument, HasSubstr("non-finite")));
}

// A wall facing the camera at depth z: the spread of the measured depths.
double DepthSpread(double z, const DepthCameraParams& camera) {
  auto caster = RayCaster::Create();
  KS_CHECK(caster.ok());
  KS_CHECK((*caster)
               ->AddMesh(Transformed(
                             BoxMesh({10, 10, 0.01}),
                             Eigen::Isometry3d(Eigen::Translation3d(0, 0, z))),
                         1)
               .ok());
  KS_CHECK((*caster)->Commit().ok());
  Rng rng(5);
  const DepthFrame frame = RenderDepth(**caster, Eigen::Isometry3d::Identity(),
                                       camera, rng, {200, 150, 440, 330});
  double sum = 0, sum2 = 0;
  int n = 0;
  for (float d : frame.depth) {
    if (!std::isfinite(d)) continue;
    sum += d;
    sum2 += static_cast<double>(d) * d;
    ++n;
  }
  const double mean = sum / n;
  return std::sqrt(sum2 / n - mean * mean);
}

TEST(DepthCameraTest, NoiseGrowsWithTheSquareOfDistance) {
  DepthCameraParams camera;
  camera.disparity_step = 0;  // noise only
  const double s1 = DepthSpread(1.0, camera), s2 = DepthSpread(2.0, camera);
  EXPECT_NEAR(s1, camera.noise_coefficient * 1.0, 0.1e-3);
  EXPECT_NEAR(s2 / s1, 4.0, 0.3);
  // Quantisation alone: depths take the values focal*baseline/(k*step).
  DepthCameraParams q;
  q.noise_coefficient = 0;
  auto caster = RayCaster::Create();
  ASSERT_OK(caster);
  ASSERT_OK((*caster)->AddMesh(
      Transformed(BoxMesh({10, 10, 0.01}),
                  Eigen::Isometry3d(Eigen::Translation3d(0, 0, 1.0))),
      1));
  ASSERT_OK((*caster)->Commit());
  Rng rng(1);
  const DepthFrame frame = RenderDepth(**caster, Eigen::Isometry3d::Identity(),
                                       q, rng, {300, 200, 340, 280});
  const double fb = q.fx * q.baseline;
  for (float d : frame.depth) {
    if (!std::isfinite(d)) continue;
    const double steps = fb / d / q.disparity_step;
    EXPECT_NEAR(steps, std::round(steps), 1e-3);
  }
}

TEST(DepthCameraTest, LookAtPointsTheOpticalAxisAtTheTarget) {
  const Eigen::Isometry3d X_WC = LookAt({1, 0, 1}, {0, 0, 0});
  const Eigen::Vector3d axis = X_WC.linear().col(2);
  EXPECT_TRUE(axis.isApprox(Eigen::Vector3d(-1, 0, -1).normalized()));
  EXPECT_NEAR(X_WC.linear().determinant(), 1.0, 1e-12);
  // Image "down" (y) points down in the world.
  EXPECT_LT(X_WC.linear().col(1).z(), 0);
}

TEST(HouseholdTest, AtLeastTwentyCategoriesEachWithSeveralPoses) {
  const auto& names = HouseholdCategories();
  EXPECT_GE(names.size(), 20u);
  for (const char* pair : {"mug", "cup", "bowl", "plate"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), pair), names.end());
  }
  for (const auto& name : names) {
    Rng rng(3);
    auto model = MakeHouseholdObject(name, rng);
    ASSERT_OK(model);
    EXPECT_EQ(model->category, name);
    EXPECT_GE(model->poses.size(), 2u) << name;
    EXPECT_FALSE(model->mesh.empty()) << name;
    EXPECT_FALSE(model->parameters.empty()) << name;
    for (const auto& pose : model->poses) {
      EXPECT_FALSE(pose.affordance.empty()) << name << " " << pose.name;
      const Eigen::Isometry3d X_TO = RestingPose(model->mesh, pose.R_TO);
      const Eigen::AlignedBox3d box = Bounds(Transformed(model->mesh, X_TO));
      EXPECT_NEAR(box.min().z(), 0.0, 1e-12) << name << " rests on the table";
    }
  }
  Rng rng(1);
  EXPECT_THAT(MakeHouseholdObject("unicorn", rng),
              testing::StatusIs(StatusCode::kNotFound));
}

TEST(HouseholdTest, InstancesVaryInSizeAndProportion) {
  std::vector<double> ratios;
  for (int i = 1; i <= 5; ++i) {
    Rng rng = InstanceRng(1, "mug", i);
    auto mug = MakeHouseholdObject("mug", rng);
    ASSERT_OK(mug);
    const Eigen::Vector3d size = Bounds(mug->mesh).sizes();
    ratios.push_back(size.z() / size.y());
  }
  const auto [lo, hi] = std::minmax_element(ratios.begin(), ratios.end());
  EXPECT_GT(*hi - *lo, 0.1);
}

TEST(HouseholdTest, MugsAreTallerThanCupsAndBowlsDeeperThanPlates) {
  double mug = 0, cup = 0, bowl = 0, plate = 0;
  for (int i = 1; i <= 10; ++i) {
    auto aspect = [&](const std::string& c) {
      Rng rng = InstanceRng(1, c, i);
      auto m = MakeHouseholdObject(c, rng);
      KS_CHECK(m.ok());
      const Eigen::Vector3d s = Bounds(m->mesh).sizes();
      return s.z() / s.y();
    };
    mug += aspect("mug");
    cup += aspect("cup");
    bowl += aspect("bowl");
    plate += aspect("plate");
  }
  EXPECT_GT(mug, 1.5 * cup);
  EXPECT_GT(bowl, 2.0 * plate);
}

TEST(RenderObjectViewsTest, ViewsAreInTheCameraFrameWithTheirGroundTruth) {
  Rng rng = InstanceRng(2, "bottle", 1);
  auto model = MakeHouseholdObject("bottle", rng);
  ASSERT_OK(model);
  ViewDatasetParams params;
  auto views = RenderObjectViews(*model, 2, params, rng);
  ASSERT_OK(views);
  ASSERT_EQ(views->size(), 2 * model->poses.size());
  for (const ObjectView& v : *views) {
    EXPECT_GE(static_cast<int>(v.cloud.size()), params.min_points);
    // Every point is in front of the camera and close to the object's box.
    const Eigen::AlignedBox3d box = Bounds(model->mesh);
    const Eigen::Isometry3d X_OC = v.X_CO.inverse();
    for (const auto& p : v.cloud.points) {
      EXPECT_GT(p.z(), params.camera.min_depth);
      const Eigen::Vector3d p_O = X_OC * p;
      EXPECT_LT(box.exteriorDistance(p_O), 0.01);
    }
    // The table normal points from the table towards the camera.
    const Eigen::Vector3d n = v.X_CT.linear().col(2);
    EXPECT_LT(n.dot(v.X_CT.translation()), 0);
    auto good = perception::ComputeTableGood(v.cloud, n);
    EXPECT_OK(good);
  }
}

TEST(RenderObjectViewsTest, UprightAndToppledDifferInTableFrameGood) {
  Rng rng = InstanceRng(4, "bottle", 1);
  auto model = MakeHouseholdObject("bottle", rng);
  ASSERT_OK(model);
  auto views = RenderObjectViews(*model, 1, ViewDatasetParams{}, rng);
  ASSERT_OK(views);
  ASSERT_EQ(views->size(), 2u);
  auto a = perception::ComputeTableGood((*views)[0].cloud,
                                        (*views)[0].X_CT.linear().col(2));
  auto b = perception::ComputeTableGood((*views)[1].cloud,
                                        (*views)[1].X_CT.linear().col(2));
  ASSERT_OK(a);
  ASSERT_OK(b);
  EXPECT_NE((*views)[0].affordance, (*views)[1].affordance);
  EXPECT_GT(perception::L1Distance(a->histogram, b->histogram), 0.5);
}

ViewDatasetParams SmallViews(uint64_t seed) {
  ViewDatasetParams p;
  p.seed = seed;
  p.categories = {"mug", "plate", "spoon"};
  p.instances = 2;
  p.views_per_pose = 1;
  return p;
}

TEST(WriteViewDatasetTest, SameSeedSameBytesOtherSeedOtherBytes) {
  TempDir a, b, c;
  ASSERT_OK(WriteViewDataset(a.path(), SmallViews(11)));
  ASSERT_OK(WriteViewDataset(b.path(), SmallViews(11)));
  ASSERT_OK(WriteViewDataset(c.path(), SmallViews(12)));
  const auto ta = ReadTree(a.path()), tb = ReadTree(b.path()),
             tc = ReadTree(c.path());
  ASSERT_GT(ta.size(), 10u);
  EXPECT_TRUE(ta == tb) << "same seed, different bytes";
  ASSERT_EQ(ta.size(), tc.size());
  int differing = 0;
  for (const auto& [path, bytes] : ta) differing += tc.at(path) != bytes;
  EXPECT_GT(differing, static_cast<int>(ta.size()) / 2);
}

TEST(WriteViewDatasetTest, WritesTheWashingtonLayoutWithGroundTruth) {
  TempDir dir;
  auto stats = WriteViewDataset(dir.path(), SmallViews(1));
  ASSERT_OK(stats);
  EXPECT_EQ(stats->categories, 3);
  EXPECT_EQ(stats->instances, 6);
  const fs::path view = fs::path(dir.path()) / "mug" / "mug_2" / "mug_2_1.pcd";
  ASSERT_TRUE(fs::exists(view));
  auto cloud = perception::ReadPointCloudFile(view.string());
  ASSERT_OK(cloud);
  const auto gt = ReadJson(fs::path(view).replace_extension(".json"));
  EXPECT_EQ(gt["category"], "mug");
  EXPECT_EQ(gt["instance"], "mug_2");
  EXPECT_EQ(gt["points"], cloud->cloud.size());
  EXPECT_EQ(gt["X_CO"].size(), 16u);
  EXPECT_EQ(gt["table_normal"].size(), 3u);
  EXPECT_TRUE(gt["affordance"].is_string());
  EXPECT_TRUE(gt["pose"].is_string());
  const auto manifest = ReadJson(fs::path(dir.path()) / "dataset.json");
  EXPECT_EQ(manifest["categories"].size(), 3u);
  EXPECT_EQ(manifest["seed"], 1);
}

TEST(WriteViewDatasetTest, AddingACategoryLeavesTheOthersUnchanged) {
  TempDir a, b;
  ViewDatasetParams p = SmallViews(3);
  p.categories = {"mug"};
  ASSERT_OK(WriteViewDataset(a.path(), p));
  p.categories = {"can", "mug"};
  ASSERT_OK(WriteViewDataset(b.path(), p));
  const auto ta = ReadTree(a.path() + "/mug"), tb = ReadTree(b.path() + "/mug");
  EXPECT_TRUE(ta == tb);
}

TEST(WriteViewDatasetTest, RejectsBadParamsNamingTheField) {
  TempDir dir;
  ViewDatasetParams p = SmallViews(1);
  p.instances = 0;
  EXPECT_THAT(
      WriteViewDataset(dir.path(), p),
      testing::StatusIs(StatusCode::kInvalidArgument, HasSubstr("instances")));
  p = SmallViews(1);
  p.categories = {"mug", "unicorn"};
  EXPECT_THAT(
      WriteViewDataset(dir.path(), p),
      testing::StatusIs(StatusCode::kInvalidArgument, HasSubstr("unicorn")));
  p = SmallViews(1);
  p.viewpoint.max_elevation_degrees = 95;
  EXPECT_THAT(
      WriteViewDataset(dir.path(), p),
      testing::StatusIs(StatusCode::kInvalidArgument, HasSubstr("elevation")));
  p = SmallViews(1);
  p.ycb_root = dir.path() + "/no-such-folder";
  EXPECT_THAT(WriteViewDataset(dir.path(), p),
              testing::StatusIs(StatusCode::kNotFound));
}

TEST(WriteSceneDatasetTest, OrganizedCloudsWithMosdLabels) {
  TempDir dir;
  SceneDatasetParams p;
  p.scenes = 2;
  p.min_objects = 3;
  p.max_objects = 3;
  ASSERT_OK(WriteSceneDataset(dir.path(), p));
  perception::CloudReadOptions keep;
  keep.keep_non_finite = true;
  auto scene =
      perception::ReadPointCloudFile(dir.path() + "/scene_1.pcd", keep);
  ASSERT_OK(scene);
  const perception::PointCloud& cloud = scene->cloud;
  EXPECT_EQ(cloud.width, 640u);
  EXPECT_EQ(cloud.height, 480u);
  ASSERT_TRUE(cloud.has_labels());
  const auto gt = ReadJson(fs::path(dir.path()) / "scene_1.json");
  std::map<uint32_t, size_t> counts;
  for (size_t i = 0; i < cloud.size(); ++i) {
    const uint32_t label = cloud.labels[i];
    ++counts[label];
    // 0 exactly where there is no point; else table (1) or an object.
    EXPECT_EQ(label == 0, !perception::IsFinite(cloud.points[i]));
    EXPECT_TRUE(label <= 1 || (label >= 20 && label % 10 == 0)) << label;
  }
  EXPECT_GT(counts[1], 10000u);
  for (const auto& obj : gt["objects"]) {
    const uint32_t label = obj["label"];
    EXPECT_EQ(counts[label], obj["visible_points"].get<size_t>());
  }
  EXPECT_EQ(gt["objects"].size(), 3u);
  // The table plane holds the table points.
  const auto plane = gt["table"]["plane"];
  const Eigen::Vector4d pl(plane[0], plane[1], plane[2], plane[3]);
  for (size_t i = 0; i < cloud.size(); i += 97) {
    if (cloud.labels[i] != 1) continue;
    EXPECT_LT(std::abs(pl.head<3>().dot(cloud.points[i]) + pl[3]), 0.03);
  }
}

TEST(YcbTest, LoadsTheSharedMeshesWhenPresent) {
  SKIP_WITHOUT_SHARED_DATA(root, "meshes/ycb");
  auto models = LoadYcbModels(root);
  ASSERT_OK(models);
  EXPECT_GE(models->size(), 10u);
  for (const ObjectModel& m : *models) {
    EXPECT_EQ(m.category.rfind("ycb_", 0), 0u) << m.category;
    EXPECT_FALSE(m.mesh.empty());
    EXPECT_NEAR(Bounds(m.mesh).min().z(), 0.0, 1e-12);
    EXPECT_GE(m.poses.size(), 2u);
  }
}

TEST(YcbTest, ObjErrorsNameTheFile) {
  TempDir dir;
  EXPECT_THAT(LoadObjMesh(dir.path() + "/missing.obj"),
              testing::StatusIs(StatusCode::kNotFound, HasSubstr("missing")));
  const std::string empty = dir.path() + "/empty.obj";
  std::ofstream(empty) << "# nothing\nv 0 0 0\n";
  EXPECT_THAT(
      LoadObjMesh(empty),
      testing::StatusIs(StatusCode::kInvalidArgument, HasSubstr("no faces")));
  const std::string tri = dir.path() + "/tri.obj";
  std::ofstream(tri) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 4 3\n";
  auto mesh = LoadObjMesh(tri);
  ASSERT_OK(mesh);
  EXPECT_EQ(mesh->triangles.size(), 2u);
}

}  // namespace
}  // namespace engram::datagen
