# PCL stays inside the .cc files listed with it; the headers use Eigen only.
add_library(engram_perception point_cloud.cc good.cc colour_histogram.cc
            cloud_io.cc ply_header.cc
            baselines.cc
            pose.cc normals.cc spin_image.cc)
engram_target_options(engram_perception PCH std eigen)
target_link_libraries(engram_perception PUBLIC engram_common Eigen3::Eigen
                      PRIVATE engram_pcl)
# Scenes: detection, tracking, working memory, segmentation scores.
target_sources(engram_perception PRIVATE oriented_box.cc detection.cc
               segmentation_metrics.cc scene_baselines.cc)
target_sources(engram_perception PRIVATE scene_tracker.cc)
# The stages of detection (detection.h), one concept each; of them only
# detection_nodes.cc includes PCL.
target_sources(engram_perception PRIVATE detection_params.cc detection_nodes.cc
               table_plane.cc segment_graph.cc fragment_absorption.cc
               patch_segmentation.cc part_linking.cc)
