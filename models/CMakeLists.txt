# The learners: pure, in memory, deterministic (docs/design.md section 11).
add_library(engram_models category_model.cc category_recognizer.cc
            affordance_memory.cc
            grasp_memory.cc grasp_selection.cc grasp_scoring.cc
            grasp_key_points.cc grasp_transfer.cc grasp_checks.cc)
engram_target_options(engram_models PCH std eigen)
target_link_libraries(engram_models PUBLIC engram_common engram_perception
                      Eigen3::Eigen)
