// Colour in engram_datagen: painted meshes, the hit triangle and its colour,
// shading, illumination and sensor noise, the palettes (whose families
// overlap across categories, so that colour alone cannot name a category),
// and the datasets: coloured views and scenes, deterministic, with exactly
// the points they have without colour, and `--no-colour` files in the
// layout of a shape-only generator.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "perception/cloud_io.h"
#include "tests/testing/engram_cli.h"
#include "tests/testing/status_matchers.h"
#include "tests/testing/temp_dir.h"
#include "tools/datagen/colour_palette.h"
#include "tools/datagen/dataset.h"
#include "tools/datagen/depth_camera.h"
#include "tools/datagen/household.h"
#include "tools/datagen/mesh.h"
#include "tools/datagen/object_parts.h"
#include "tools/datagen/ray_caster.h"

namespace engram::datagen {
namespace {

namespace fs = std::filesystem;
using ::engram::testing::TempDir;
using perception::Rgb;
using ::testing::HasSubstr;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

nlohmann::json ReadJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

perception::PointCloud ReadCloud(const fs::path& p) {
  perception::CloudReadOptions keep;
  keep.keep_non_finite = true;
  auto read = perception::ReadPointCloudFile(p.string(), keep);
  KS_CHECK(read.ok()) << read.status().ToString();
  return read->cloud;
}

// The FIELDS line of a PCD file's header.
std::string PcdFields(const fs::path& p) {
  std::istringstream in(Slurp(p));
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("FIELDS", 0) == 0) return line;
  }
  return "";
}

std::vector<fs::path> Files(const std::string& root, const std::string& ext) {
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (e.is_regular_file() && e.path().extension() == ext) {
      out.push_back(fs::relative(e.path(), root));
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Hue (degrees), saturation, value of an sRGB colour.
Eigen::Vector3d ToHsv(const Rgb& c) {
  const double r = c[0] / 255.0, g = c[1] / 255.0, b = c[2] / 255.0;
  const double hi = std::max({r, g, b}), lo = std::min({r, g, b});
  const double d = hi - lo;
  double h = 0;
  if (d > 0) {
    if (hi == r) {
      h = 60 * std::fmod((g - b) / d + 6, 6.0);
    } else if (hi == g) {
      h = 60 * ((b - r) / d + 2);
    } else {
      h = 60 * ((r - g) / d + 4);
    }
  }
  return {h, hi > 0 ? d / hi : 0.0, hi};
}

TEST(MeshColourTest, AppendTransformAndScaleKeepTriangleColours) {
  TriangleMesh red = BoxMesh({1, 1, 1});
  red.colors.assign(red.triangles.size(), Rgb{200, 10, 10});
  TriangleMesh plain = BoxMesh({1, 1, 1});
  TriangleMesh m = plain;
  Append(m, red);
  ASSERT_EQ(m.colors.size(), m.triangles.size());
  EXPECT_EQ(m.colors.front(), kUnpaintedColour);
  EXPECT_EQ(m.colors.back(), (Rgb{200, 10, 10}));
  Append(m, plain);
  ASSERT_EQ(m.colors.size(), m.triangles.size());
  EXPECT_EQ(m.colors.back(), kUnpaintedColour);
  const TriangleMesh moved =
      Scaled(Transformed(m, Eigen::Isometry3d(Eigen::Translation3d(1, 2, 3))),
             {2, 2, 2});
  EXPECT_EQ(moved.colors, m.colors);
  EXPECT_EQ(TriangleColour(plain, 0), kUnpaintedColour);
  EXPECT_EQ(TriangleColour(m, 12), (Rgb{200, 10, 10}));
  // Unpainted meshes stay unpainted.
  TriangleMesh both = plain;
  Append(both, plain);
  EXPECT_FALSE(both.has_colors());
}

TEST(RayCasterColourTest, ReportsTheHitTriangleAndItsColour) {
  TriangleMesh box = BoxMesh({1, 1, 1});
  for (size_t t = 0; t < box.triangles.size(); ++t) {
    box.colors.push_back(Rgb{static_cast<uint8_t>(10 * t), 0, 0});
  }
  auto caster = RayCaster::Create();
  ASSERT_OK(caster);
  ASSERT_OK((*caster)->AddMesh(box, 1));
  ASSERT_OK((*caster)->AddMesh(
      Transformed(BoxMesh({1, 1, 1}),
                  Eigen::Isometry3d(Eigen::Translation3d(5, 0, 0))),
      2));
  ASSERT_OK((*caster)->Commit());
  const auto down = (*caster)->Cast({0.1, 0.2, 10}, {0, 0, -1});
  ASSERT_TRUE(down.has_value());
  ASSERT_LT(down->triangle, box.triangles.size());
  EXPECT_EQ(down->colour, box.colors[down->triangle]);
  // The hit triangle is a top one (z = 1), and the barycentrics put the hit
  // point on it.
  const auto& tri = box.triangles[down->triangle];
  const Eigen::Vector3d p = (1 - down->u - down->v) * box.vertices[tri[0]] +
                            down->u * box.vertices[tri[1]] +
                            down->v * box.vertices[tri[2]];
  EXPECT_TRUE(p.isApprox(Eigen::Vector3d(0.1, 0.2, 1.0), 1e-5)) << p;
  const auto other = (*caster)->Cast({5.1, 0.2, 10}, {0, 0, -1});
  ASSERT_TRUE(other.has_value());
  EXPECT_EQ(other->colour, kUnpaintedColour);

  auto again = RayCaster::Create();
  ASSERT_OK(again);
  TriangleMesh bad = BoxMesh({1, 1, 1});
  bad.colors.assign(3, Rgb{1, 2, 3});
  EXPECT_THAT(
      (*again)->AddMesh(bad, 1),
      testing::StatusIs(StatusCode::kInvalidArgument, HasSubstr("colours")));
}

// A wall of colour `albedo` facing the camera at 1 m, rendered in colour.
DepthFrame RenderWall(const Rgb& albedo, const Illumination& light,
                      uint64_t colour_seed, const PixelRect& roi) {
  TriangleMesh wall =
      Transformed(BoxMesh({10, 10, 0.01}),
                  Eigen::Isometry3d(Eigen::Translation3d(0, 0, 1)));
  wall.colors.assign(wall.triangles.size(), albedo);
  auto caster = RayCaster::Create();
  KS_CHECK(caster.ok());
  KS_CHECK((*caster)->AddMesh(wall, 1).ok());
  KS_CHECK((*caster)->Commit().ok());
  Rng rng(5), colour_rng(colour_seed);
  return RenderRgbd(**caster, Eigen::Isometry3d::Identity(),
                    DepthCameraParams{}, rng, light, colour_rng, roi);
}

TEST(DepthCameraColourTest, ShadingIlluminationAndNoise) {
  const PixelRect centre{300, 220, 340, 260};
  Illumination light;
  light.noise_sigma = 0;
  // Facing the camera, under neutral light, a surface shows its colour.
  DepthFrame frame = RenderWall({200, 100, 50}, light, 1, centre);
  const size_t mid = 240 * 640 + 320;
  EXPECT_NEAR(frame.colors[mid][0], 200, 1);
  EXPECT_NEAR(frame.colors[mid][1], 100, 1);
  EXPECT_NEAR(frame.colors[mid][2], 50, 1);
  EXPECT_EQ(frame.colors[0], (Rgb{0, 0, 0})) << "no return: black";
  // Warm dim light: less blue than red, darker.
  light.brightness = 0.8;
  light.gain = ChannelGains(2700);
  frame = RenderWall({200, 200, 200}, light, 1, centre);
  EXPECT_GT(frame.colors[mid][0], frame.colors[mid][2] + 40);
  EXPECT_LT(frame.colors[mid][1], 200);
  // Noise: about sigma per channel on a flat patch, and its own stream.
  Illumination noisy;
  frame = RenderWall({120, 120, 120}, noisy, 7, centre);
  double sum = 0, sum2 = 0;
  int n = 0;
  for (const Rgb& c : frame.colors) {
    if (c == Rgb{0, 0, 0}) continue;
    sum += c[1];
    sum2 += c[1] * c[1];
    ++n;
  }
  ASSERT_GT(n, 1000);
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 120, 1.0);
  EXPECT_NEAR(sd, noisy.noise_sigma, 0.5);
  const DepthFrame other = RenderWall({120, 120, 120}, noisy, 8, centre);
  EXPECT_NE(other.colors, frame.colors);
  ASSERT_EQ(other.depth.size(), frame.depth.size());
  EXPECT_EQ(0, std::memcmp(other.depth.data(), frame.depth.data(),
                           frame.depth.size() * sizeof(float)))
      << "colour noise moved a point";
}

TEST(DepthCameraColourTest, ColourLeavesTheDepthsAlone) {
  auto caster = RayCaster::Create();
  ASSERT_OK(caster);
  ASSERT_OK((*caster)->AddMesh(
      Transformed(EllipsoidMesh({0.2, 0.3, 0.2}),
                  Eigen::Isometry3d(Eigen::Translation3d(0, 0, 1.2))),
      3));
  ASSERT_OK((*caster)->Commit());
  Rng a(9), b(9), colour_rng(1);
  const DepthFrame depth =
      RenderDepth(**caster, Eigen::Isometry3d::Identity(), {}, a);
  const DepthFrame rgbd = RenderRgbd(**caster, Eigen::Isometry3d::Identity(),
                                     {}, b, Illumination{}, colour_rng);
  EXPECT_EQ(depth.mesh_id, rgbd.mesh_id);
  ASSERT_EQ(depth.depth.size(), rgbd.depth.size());
  EXPECT_EQ(0, std::memcmp(depth.depth.data(), rgbd.depth.data(),
                           depth.depth.size() * sizeof(float)));
  EXPECT_EQ(a.Next(), b.Next()) << "same geometric draws";
  EXPECT_TRUE(depth.colors.empty());
  ASSERT_EQ(rgbd.colors.size(), rgbd.depth.size());
  const perception::PointCloud cloud = PointsOfMesh(rgbd, {}, 3);
  EXPECT_EQ(cloud.colors.size(), cloud.size());
  EXPECT_EQ(ToOrganizedCloud(rgbd, {}).colors.size(), 640u * 480u);
  EXPECT_FALSE(PointsOfMesh(depth, {}, 3).has_colors());
}

TEST(IlluminationTest, WarmToCoolWithUnitLuma) {
  for (double k : {2700.0, 4000.0, 6500.0, 7500.0}) {
    const auto g = ChannelGains(k);
    EXPECT_NEAR(0.2126 * g[0] + 0.7152 * g[1] + 0.0722 * g[2], 1.0, 1e-12);
  }
  const auto warm = ChannelGains(2700), white = ChannelGains(6500),
             cool = ChannelGains(7500);
  EXPECT_GT(warm[0], warm[1]);
  EXPECT_GT(warm[1], warm[2]);
  EXPECT_NEAR(white[0], 1.0, 0.01);
  EXPECT_NEAR(white[2], 1.0, 0.02);
  EXPECT_GT(cool[2], cool[0]);
  Rng rng(3);
  for (int i = 0; i < 100; ++i) {
    const Illumination light = DrawIllumination(rng);
    EXPECT_GE(light.brightness, 0.7);
    EXPECT_LT(light.brightness, 1.15);
    EXPECT_GE(light.kelvin, 2700);
    EXPECT_LT(light.kelvin, 7500);
  }
}

TEST(PaletteTest, EveryEntryNamesAFamilyAndAnEarlierPart) {
  for (const std::string& category : PaletteCategories()) {
    const auto* parts = CategoryPalette(category);
    ASSERT_NE(parts, nullptr);
    ASSERT_FALSE(parts->empty()) << category;
    std::set<std::string> earlier;
    for (const PartPalette& part : *parts) {
      EXPECT_FALSE(part.palette.empty()) << category << " " << part.part;
      for (const PaletteEntry& e : part.palette) {
        EXPECT_NE(FindColourFamily(e.family), nullptr)
            << category << " " << part.part << " " << e.family;
        EXPECT_GT(e.weight, 0);
      }
      if (part.same_as != nullptr) {
        EXPECT_EQ(earlier.count(part.same_as), 1u)
            << category << " " << part.part;
        EXPECT_GT(part.same_probability, 0);
        EXPECT_LT(part.same_probability, 1);
      }
      EXPECT_TRUE(earlier.insert(part.part).second) << "twice: " << part.part;
    }
  }
  for (const std::string& c : HouseholdCategories()) {
    EXPECT_NE(CategoryPalette(c), nullptr) << c;
  }
  EXPECT_EQ(CategoryPalette("unicorn"), nullptr);
  Rng rng(1);
  const auto unknown = DrawPartColours("unicorn", rng);
  ASSERT_EQ(unknown.size(), 1u);
  EXPECT_NE(FindColourFamily(unknown[0].family), nullptr);
}

TEST(PaletteTest, ColoursStayInsideTheirFamily) {
  Rng rng(2);
  for (const ColourFamily& f : ColourFamilies()) {
    for (int i = 0; i < 200; ++i) {
      const Rgb c = DrawColour(f, rng);
      const Eigen::Vector3d hsv = ToHsv(c);
      // Rounding to 8 bits moves value and saturation by ~1/255 and the hue
      // of a dull colour by a few degrees.
      EXPECT_GE(hsv[2], f.value_lo - 0.01) << f.name;
      EXPECT_LE(hsv[2], f.value_hi + 0.01) << f.name;
      EXPECT_GE(hsv[1], f.saturation_lo - 0.03) << f.name;
      EXPECT_LE(hsv[1], f.saturation_hi + 0.03) << f.name;
      if (f.saturation_lo < 0.3) continue;  // hue barely defined
      const double lo = f.hue_lo, hi = f.hue_hi;
      const bool wraps = lo > hi;
      const double h = hsv[0];
      const bool inside =
          wraps ? (h >= lo - 3 || h <= hi + 3) : (h >= lo - 3 && h <= hi + 3);
      EXPECT_TRUE(inside) << f.name << " hue " << h;
    }
  }
  EXPECT_EQ(HsvToRgb(0, 1, 1), (Rgb{255, 0, 0}));
  EXPECT_EQ(HsvToRgb(120, 1, 1), (Rgb{0, 255, 0}));
  EXPECT_EQ(HsvToRgb(240, 1, 0.5), (Rgb{0, 0, 128}));
  EXPECT_EQ(HsvToRgb(77, 0, 1), (Rgb{255, 255, 255}));
}

TEST(PaletteTest, EveryPartABuilderNamesIsPaintedAndHasTriangles) {
  for (const std::string& category : HouseholdCategories()) {
    Rng rng = InstanceRng(1, category, 1);
    auto model = MakeHouseholdObject(category, rng);
    ASSERT_OK(model);
    const TriangleMesh before = model->mesh;
    std::set<std::string> palette_parts;
    for (const PartPalette& p : *CategoryPalette(category)) {
      palette_parts.insert(p.part);
    }
    ASSERT_EQ(model->triangle_part.size(), model->mesh.triangles.size())
        << category;
    std::map<std::string, size_t> triangles;
    for (uint8_t p : model->triangle_part) ++triangles[model->parts.at(p)];
    for (const std::string& part : model->parts) {
      EXPECT_EQ(palette_parts.count(part), 1u) << category << " " << part;
      EXPECT_GT(triangles[part], 0u) << category << " " << part;
    }
    EXPECT_EQ(model->parts.size(), palette_parts.size()) << category;
    Rng colour_rng = ColourRng(1, category, 1);
    PaintObject(*model, colour_rng);
    EXPECT_EQ(model->mesh.vertices, before.vertices) << category;
    EXPECT_EQ(model->mesh.triangles, before.triangles) << category;
    ASSERT_EQ(model->mesh.colors.size(), model->mesh.triangles.size());
    for (size_t t = 0; t < model->mesh.triangles.size(); ++t) {
      const std::string& part = model->parts[model->triangle_part[t]];
      const auto it =
          std::find_if(model->colours.begin(), model->colours.end(),
                       [&](const PartColour& c) { return c.part == part; });
      ASSERT_NE(it, model->colours.end());
      EXPECT_EQ(model->mesh.colors[t], it->rgb) << category << " " << part;
    }
  }
  // A mug's inside is inside: nearer the axis than its outer wall.
  Rng rng(4);
  auto mug = MakeHouseholdObject("mug", rng);
  ASSERT_OK(mug);
  std::map<std::string, std::pair<double, int>> radius;
  for (size_t t = 0; t < mug->mesh.triangles.size(); ++t) {
    const auto& tri = mug->mesh.triangles[t];
    const Eigen::Vector3d c =
        (mug->mesh.vertices[tri[0]] + mug->mesh.vertices[tri[1]] +
         mug->mesh.vertices[tri[2]]) /
        3;
    auto& [sum, n] = radius[mug->parts[mug->triangle_part[t]]];
    sum += std::hypot(c.x(), c.y());
    ++n;
  }
  EXPECT_LT(radius["inside"].first / radius["inside"].second,
            radius["body"].first / radius["body"].second);
}

// The categories whose base part has a characteristic hue (docs/datagen.md).
const std::set<std::string>& Characteristic() {
  static const auto* c = new std::set<std::string>{"banana", "lemon", "orange"};
  return *c;
}

TEST(PaletteTest, ColourFamiliesOverlapAcrossCategories) {
  // The family of the base part of 400 instances of every category.
  constexpr int kInstances = 400;
  std::map<std::string, std::map<std::string, int>> counts;  // cat -> fam
  for (const std::string& category : HouseholdCategories()) {
    for (int i = 1; i <= kInstances; ++i) {
      Rng rng = ColourRng(1, category, i);
      ++counts[category][DrawPartColours(category, rng).front().family];
    }
  }
  auto top = [&](const std::string& category) {
    const auto& c = counts.at(category);
    return std::max_element(
               c.begin(), c.end(),
               [](auto& a, auto& b) { return a.second < b.second; })
        ->first;
  };
  // Most categories' commonest family is another category's commonest too.
  int shared_top = 0;
  for (const auto& [category, c] : counts) {
    for (const auto& [other, d] : counts) {
      if (other != category && top(other) == top(category)) {
        ++shared_top;
        break;
      }
    }
  }
  EXPECT_GE(shared_top, 20) << "of " << counts.size();
  // No family is one category's own: each drawn for at least 5% of some
  // category is drawn for at least 5% of another one too, the
  // characteristic hues included.
  std::map<std::string, std::set<std::string>> users;  // fam -> cats
  for (const auto& [category, c] : counts) {
    for (const auto& [family, n] : c) {
      if (n >= kInstances / 20) users[family].insert(category);
    }
  }
  for (const auto& [family, categories] : users) {
    EXPECT_GE(categories.size(), 2u)
        << family << " is only " << *categories.begin() << "'s";
  }
  // Naming the category from the base part's family alone, as well as one
  // can (each family's commonest category), is right for few instances.
  std::map<std::string, int> best;
  for (const auto& [category, c] : counts) {
    for (const auto& [family, n] : c) best[family] = std::max(best[family], n);
  }
  int right = 0;
  for (const auto& [family, n] : best) right += n;
  const double categories = static_cast<double>(counts.size());
  const double accuracy = right / (kInstances * categories);
  EXPECT_LT(accuracy, 0.35);
  EXPECT_GT(accuracy, 1.0 / categories) << "colour says something";
  std::printf("naming the category from its base colour family: %.1f%%\n",
              100 * accuracy);
  // The characteristic categories do keep their hue on most instances.
  for (const std::string& c : Characteristic()) {
    EXPECT_GE(counts[c][top(c)], kInstances * 6 / 10) << c;
  }
}

ViewDatasetParams SmallColourViews(uint64_t seed) {
  ViewDatasetParams p;
  p.seed = seed;
  p.categories = {"bottle", "mug", "orange"};
  p.instances = 2;
  p.views_per_pose = 1;
  return p;
}

SceneDatasetParams SmallScenes(bool colour) {
  SceneDatasetParams p;
  p.seed = 4;
  p.scenes = 2;
  p.min_objects = 3;
  p.max_objects = 4;
  p.colour = colour;
  return p;
}

TEST(ColourDatasetTest, ViewsCarryShadedColoursOfTheirParts) {
  TempDir dir;
  ASSERT_OK(WriteViewDataset(dir.path(), SmallColourViews(5)));
  EXPECT_EQ(ReadJson(fs::path(dir.path()) / "dataset.json")["colour"], true);
  int views = 0;
  for (const fs::path& rel : Files(dir.path(), ".pcd")) {
    const fs::path pcd = fs::path(dir.path()) / rel;
    EXPECT_EQ(PcdFields(pcd), "FIELDS x y z rgb") << rel;
    const perception::PointCloud cloud = ReadCloud(pcd);
    ASSERT_EQ(cloud.colors.size(), cloud.size()) << rel;
    const auto gt = ReadJson(fs::path(pcd).replace_extension(".json"));
    const auto& parts = gt["colour"]["parts"];
    const std::string category = gt["category"];
    const auto* palette = CategoryPalette(category);
    ASSERT_EQ(parts.size(), palette->size());
    for (size_t i = 0; i < parts.size(); ++i) {
      EXPECT_EQ(parts[i]["part"], (*palette)[i].part);
      EXPECT_NE(FindColourFamily(parts[i]["family"].get<std::string>()),
                nullptr);
    }
    // Every point is the colour of some part, shaded between the ambient
    // floor and full light, give or take the noise.
    const auto& light = gt["colour"]["illumination"];
    const double brightness = light["brightness"], sigma = light["noise_sigma"],
                 ambient = light["ambient"];
    const double floor_shade =
        ambient + (1 - ambient) * DepthCameraParams{}.min_incidence_cos;
    std::set<Rgb> distinct;
    for (const Rgb& c : cloud.colors) {
      distinct.insert(c);
      bool explained = false;
      for (const auto& part : parts) {
        bool fits = true;
        for (size_t k = 0; k < 3; ++k) {
          const double full = part["rgb"][k].get<double>() * brightness *
                              light["gain"][k].get<double>();
          const double lo =
              std::clamp(full * floor_shade - 5 * sigma, 0.0, 255.0);
          const double hi = std::clamp(full + 5 * sigma, 0.0, 255.0);
          fits = fits && c[k] >= lo - 0.5 && c[k] <= hi + 0.5;
        }
        explained = explained || fits;
      }
      ASSERT_TRUE(explained) << rel << " colour " << int{c[0]} << " "
                             << int{c[1]} << " " << int{c[2]};
    }
    EXPECT_GT(distinct.size(), 20u) << "shading and noise vary the colour";
    ++views;
  }
  EXPECT_EQ(views, 2 * 2 + 2 * 3 + 2 * 2);  // bottle, mug, orange poses
}

TEST(ColourDatasetTest, ScenesAreColouredAndBlackWhereThereIsNoPoint) {
  TempDir dir;
  ASSERT_OK(WriteSceneDataset(dir.path(), SmallScenes(true)));
  const fs::path pcd = fs::path(dir.path()) / "scene_1.pcd";
  EXPECT_EQ(PcdFields(pcd), "FIELDS x y z rgb label");
  const perception::PointCloud cloud = ReadCloud(pcd);
  ASSERT_EQ(cloud.colors.size(), cloud.size());
  const auto gt = ReadJson(fs::path(dir.path()) / "scene_1.json");
  const auto table = gt["colour"]["table"][0]["rgb"];
  const auto& light = gt["colour"]["illumination"];
  size_t table_points = 0;
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!perception::IsFinite(cloud.points[i])) {
      EXPECT_EQ(cloud.colors[i], (Rgb{0, 0, 0}));
      continue;
    }
    if (cloud.labels[i] != 1) continue;
    ++table_points;
    for (size_t k = 0; k < 3; ++k) {
      const double full = table[k].get<double>() *
                          light["brightness"].get<double>() *
                          light["gain"][k].get<double>();
      EXPECT_LE(cloud.colors[i][k], std::min(255.0, full + 16)) << i;
    }
  }
  EXPECT_GT(table_points, 10000u);
  for (const auto& object : gt["objects"]) {
    const std::string category = object["category"];
    EXPECT_EQ(object["colour"]["parts"].size(),
              CategoryPalette(category)->size());
  }
}

// Every file of `root`, JSON without its "colour" keys.
std::map<std::string, std::string> TreeWithoutColour(const std::string& root) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (!e.is_regular_file()) continue;
    const std::string rel = fs::relative(e.path(), root).string();
    if (e.path().extension() == ".json") {
      nlohmann::json j = ReadJson(e.path());
      j.erase("colour");
      if (j.contains("objects")) {
        for (auto& o : j["objects"]) o.erase("colour");
      }
      out[rel] = j.dump(2) + "\n";
    } else if (e.path().extension() != ".pcd") {
      out[rel] = Slurp(e.path());
    }
  }
  return out;
}

TEST(ColourDatasetTest, ColourMovesNoPointAndNoColourWritesTheOldLayout) {
  TempDir on, off, scenes_on, scenes_off;
  ViewDatasetParams p = SmallColourViews(6);
  ASSERT_OK(WriteViewDataset(on.path(), p));
  p.colour = false;
  ASSERT_OK(WriteViewDataset(off.path(), p));
  ASSERT_OK(WriteSceneDataset(scenes_on.path(), SmallScenes(true)));
  ASSERT_OK(WriteSceneDataset(scenes_off.path(), SmallScenes(false)));
  for (const auto& [a, b] : {std::pair{on.path(), off.path()},
                             std::pair{scenes_on.path(), scenes_off.path()}}) {
    const auto files = Files(a, ".pcd");
    ASSERT_EQ(files, Files(b, ".pcd"));
    ASSERT_FALSE(files.empty());
    for (const fs::path& rel : files) {
      const perception::PointCloud x = ReadCloud(fs::path(a) / rel);
      const perception::PointCloud y = ReadCloud(fs::path(b) / rel);
      ASSERT_EQ(x.size(), y.size()) << rel;
      EXPECT_EQ(x.labels, y.labels) << rel;
      EXPECT_EQ(x.width, y.width);
      EXPECT_EQ(x.height, y.height);
      for (size_t i = 0; i < x.size(); ++i) {
        for (int k = 0; k < 3; ++k) {
          const double u = x.points[i][k], v = y.points[i][k];
          ASSERT_TRUE(u == v || (std::isnan(u) && std::isnan(v)))
              << rel << " point " << i;
        }
      }
      EXPECT_TRUE(x.has_colors());
      EXPECT_FALSE(y.has_colors());
      const std::string fields = PcdFields(fs::path(b) / rel);
      EXPECT_TRUE(fields == "FIELDS x y z" || fields == "FIELDS x y z label")
          << fields;
    }
    // The ground truth is the same but for the colour, which is absent
    // without colour.
    EXPECT_TRUE(TreeWithoutColour(a) == TreeWithoutColour(b));
    for (const fs::path& rel : Files(b, ".json")) {
      EXPECT_EQ(Slurp(fs::path(b) / rel).find("colour"), std::string::npos)
          << rel;
    }
  }
}

TEST(ColourDatasetTest, SameSeedSameColoursOtherSeedOtherColours) {
  TempDir a, b, c;
  ASSERT_OK(WriteSceneDataset(a.path(), SmallScenes(true)));
  ASSERT_OK(WriteSceneDataset(b.path(), SmallScenes(true)));
  SceneDatasetParams other = SmallScenes(true);
  other.seed = 5;
  ASSERT_OK(WriteSceneDataset(c.path(), other));
  for (const char* name : {"scene_1.pcd", "scene_1.json", "scene_2.pcd"}) {
    EXPECT_EQ(Slurp(fs::path(a.path()) / name),
              Slurp(fs::path(b.path()) / name))
        << name;
    EXPECT_NE(Slurp(fs::path(a.path()) / name),
              Slurp(fs::path(c.path()) / name))
        << name;
  }
}

TEST(ColourDatasetTest, CliNoColourWritesShapeOnlyFiles) {
  TempDir dir;
  const std::string args = " --categories can --instances 1 --views-per-pose 1";
  ASSERT_EQ(
      engram::testing::Engram("datagen " + dir.File("rgb") + args).exit_code,
      0);
  ASSERT_EQ(engram::testing::Engram("datagen " + dir.File("xyz") + args +
                                    " --no-colour")
                .exit_code,
            0);
  EXPECT_EQ(PcdFields(dir.File("rgb") + "/can/can_1/can_1_1.pcd"),
            "FIELDS x y z rgb");
  EXPECT_EQ(PcdFields(dir.File("xyz") + "/can/can_1/can_1_1.pcd"),
            "FIELDS x y z");
  EXPECT_NE(engram::testing::Engram("datagen --help").out.find("--no-colour"),
            std::string::npos);
}

}  // namespace
}  // namespace engram::datagen
