# The C++ client: engram_api and cpp-httplib only (no PCL, no Eigen), so a
# robot links it without the perception stack.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ENGRAM_CLIENT_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
add_library(engram_client engram_client.cc)
engram_target_options(engram_client PCH std json)
target_link_libraries(engram_client PUBLIC engram_api
                      PRIVATE PkgConfig::ENGRAM_CLIENT_HTTPLIB Threads::Threads)
