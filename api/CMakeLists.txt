# Wire types and codecs; shared with clients/cpp, so: no PCL, no Eigen.
add_library(engram_api json_fields.cc base64.cc errors.cc cloud.cc
            float_cloud_codec.cc
            messages.cc scene_messages.cc routes.cc)
engram_target_options(engram_api PCH std json)
target_link_libraries(engram_api PUBLIC engram_common
                      nlohmann_json::nlohmann_json)
