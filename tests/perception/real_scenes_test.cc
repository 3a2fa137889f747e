// Detection on the real scenes of ../shared/data (skipped when absent): the
// acceptance figure on mOSD (F1 at IoU 0.5 at least 0.9, scored as
// `engram segment-eval` scores it) and on PCL's two test scenes.
#include <dirent.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "perception/cloud_io.h"
#include "perception/detection.h"
#include "perception/segmentation_metrics.h"
#include "tests/testing/shared_data.h"
#include "tests/testing/status_matchers.h"

namespace engram::perception {
namespace {

StatusOr<PointCloud> Load(const std::string& path) {
  CloudReadOptions options;
  options.keep_non_finite = true;
  ASSIGN_OR_RETURN(CloudReadResult r, ReadPointCloudFile(path, options));
  return std::move(r.cloud);
}

TEST(RealScenesTest, MosdF1AtLeastPointNineAtIou05) {
  SKIP_WITHOUT_SHARED_DATA(dir, "scenes/mosd");
  std::vector<std::string> files;
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d)) {
      const std::string name = e->d_name;
      if (name.rfind("learn", 0) == 0 && name.size() > 9 &&
          name.substr(name.size() - 4) == ".pcd") {
        files.push_back(dir + "/" + name);
      }
    }
    closedir(d);
  }
  ASSERT_EQ(files.size(), 23u) << "the README lists 23 mOSD scenes";
  std::sort(files.begin(), files.end());
  SegmentationScore total;
  for (const std::string& path : files) {
    StatusOr<PointCloud> cloud = Load(path);
    ASSERT_OK(cloud);
    ASSERT_TRUE(cloud->has_labels()) << path;
    ASSERT_TRUE(cloud->is_organized()) << path;
    StatusOr<SceneDetection> d = DetectObjects(*cloud);
    std::vector<std::vector<int>> segments;
    if (d.ok()) {
      for (DetectedObject& o : d->objects) {
        segments.push_back(std::move(o.indices));
      }
    } else {
      ADD_FAILURE() << path << ": " << d.status().ToString();
    }
    StatusOr<SegmentationScore> s = ScoreSegmentation(cloud->labels, segments);
    ASSERT_OK(s);
    total.Add(*s);
  }
  std::printf(
      "mOSD: %d objects, %d segments, %d matched: P %.3f R %.3f F1 "
      "%.3f, over %d under %d\n",
      total.objects, total.segments, total.matched, total.precision(),
      total.recall(), total.f1(), total.over_segmented, total.under_segmented);
  EXPECT_GE(total.f1(), 0.9);
}

// The object whose indices hold pixel (col, row) of an organized cloud, or
// -1.
int ObjectAt(const SceneDetection& d, uint32_t width, int col, int row) {
  const int index = row * static_cast<int>(width) + col;
  for (size_t k = 0; k < d.objects.size(); ++k) {
    const std::vector<int>& idx = d.objects[k].indices;
    if (std::binary_search(idx.begin(), idx.end(), index)) {
      return static_cast<int>(k);
    }
  }
  return -1;
}

TEST(RealScenesTest, PclMugSceneFindsTheMugAsOneObject) {
  SKIP_WITHOUT_SHARED_DATA(path,
                           "scenes/pcl/table_scene_mug_stereo_textured.pcd");
  StatusOr<PointCloud> cloud = Load(path);
  ASSERT_OK(cloud);
  StatusOr<SceneDetection> d = DetectObjects(*cloud);
  ASSERT_OK(d);
  // The scene holds one mug on a table (stereo, unorganized): one object,
  // mug-sized (a mug of about 8 cm diameter and 10 cm height, plus its
  // handle), handle included.
  ASSERT_EQ(d->objects.size(), 1u);
  const Eigen::Vector3d dims = d->objects[0].box.dimensions;
  EXPECT_GT(dims.z(), 0.08);
  EXPECT_LT(dims.z(), 0.13);
  EXPECT_GT(dims.x(), 0.10) << "the handle belongs to the mug";
  EXPECT_LT(dims.x(), 0.16);
  EXPECT_GT(d->objects[0].points.size(), 5000u);
}

// milk_cartoon_all_small_clorox.pcd: four objects on a carpet (Kinect,
// 640x480): a milk carton, an "all" detergent bottle, a Clorox bottle with
// a handle, and a small bottle very near the sensor at the bottom left. The
// last has (almost) no depth (nearer than the Kinect's minimum range), so
// no method can find it; the test checks that the data says so, and that
// the other three are each found as one object. The pixels named are
// inside each object in the image (checked by eye on the RGB).
TEST(RealScenesTest, PclMilkSceneFindsTheBottlesAndCartons) {
  SKIP_WITHOUT_SHARED_DATA(path,
                           "scenes/pcl/milk_cartoon_all_small_clorox.pcd");
  StatusOr<PointCloud> cloud = Load(path);
  ASSERT_OK(cloud);
  ASSERT_EQ(cloud->width, 640u);
  ASSERT_EQ(cloud->height, 480u);
  // The small bottle (rows 400-479, columns 40-190): no depth.
  size_t finite = 0, pixels = 0;
  for (int row = 400; row < 480; ++row) {
    for (int col = 40; col < 190; ++col) {
      ++pixels;
      finite += IsFinite(cloud->points[static_cast<size_t>(row * 640 + col)]);
    }
  }
  EXPECT_LT(finite, pixels / 10) << "the small bottle has depth after all";
  StatusOr<SceneDetection> d = DetectObjects(*cloud);
  ASSERT_OK(d);
  const int milk = ObjectAt(*d, 640, 280, 150);
  const int all = ObjectAt(*d, 640, 140, 230);
  const int clorox = ObjectAt(*d, 640, 450, 200);
  ASSERT_GE(milk, 0);
  ASSERT_GE(all, 0);
  ASSERT_GE(clorox, 0);
  EXPECT_NE(milk, all);
  EXPECT_NE(milk, clorox);
  EXPECT_NE(all, clorox);
  // Each whole: the milk carton's top and bottom, the detergent bottle's
  // label and its base, the Clorox bottle's label and its base.
  EXPECT_EQ(ObjectAt(*d, 640, 280, 80), milk);
  EXPECT_EQ(ObjectAt(*d, 640, 280, 215), milk);
  EXPECT_EQ(ObjectAt(*d, 640, 130, 260), all);
  EXPECT_EQ(ObjectAt(*d, 640, 115, 200), all);
  EXPECT_EQ(ObjectAt(*d, 640, 450, 240), clorox);
  EXPECT_EQ(ObjectAt(*d, 640, 440, 110), clorox);
  // The carton is the segmented milk view of views/good/milk.pcd (13,704
  // points, centre (-0.0625, -0.1407, 0.7906), ../shared/data/README.md).
  const DetectedObject& carton = d->objects[static_cast<size_t>(milk)];
  EXPECT_NEAR(static_cast<double>(carton.points.size()), 13704.0, 700.0);
  EXPECT_LT(
      (carton.box.center() - Eigen::Vector3d(-0.0625, -0.1407, 0.7906)).norm(),
      0.03);
  for (int k : {milk, all, clorox}) {
    const Eigen::Vector3d dims =
        d->objects[static_cast<size_t>(k)].box.dimensions;
    EXPECT_GT(dims.z(), 0.18) << "object " << k << " is bottle-sized";
    EXPECT_LT(dims.z(), 0.30) << "object " << k;
  }
  // The Clorox bottle's handle, seen behind its neck, is cut off from the
  // bottle by the band of missing depth along the neck's edge (no graph
  // edge joins them); it joins the bottle across that gap (part_gap).
  EXPECT_EQ(ObjectAt(*d, 640, 478, 120), clorox)
      << "the handle is the bottle's";
  // Without the gap rule it is a segment of its own: the test above is the
  // rule's, not an accident of the other defaults.
  DetectionParams no_gap;
  no_gap.part_gap = 0.0;
  StatusOr<SceneDetection> apart = DetectObjects(*cloud, no_gap);
  ASSERT_OK(apart);
  EXPECT_NE(ObjectAt(*apart, 640, 478, 120), ObjectAt(*apart, 640, 450, 200));
}

}  // namespace
}  // namespace engram::perception
