# PCL stays inside the .cc files listed with it; the headers use Eigen only.
add_library(engram_perception point_cloud.cc good.cc cloud_io.cc baselines.cc
            pose.cc normals.cc spin_image.cc)
engram_target_options(engram_perception PCH std eigen)
target_link_libraries(engram_perception PUBLIC engram_common Eigen3::Eigen
                      PRIVATE engram_pcl)
# Scenes: detection, tracking, working memory, segmentation scores.
target_sources(engram_perception PRIVATE oriented_box.cc detection.cc
               segmentation_metrics.cc scene_baselines.cc)
target_sources(engram_perception PRIVATE scene_tracker.cc)
