// batch_import: prior knowledge for a new knowledge base, with the C++
// client: every labelled view of a dataset folder in a few POST /v1/import
// requests.
//
//   export ENGRAM_URL=http://127.0.0.1:8080 ENGRAM_TOKEN=<teacher token>
//   engram_example_batch_import path/to/dataset/ [--batch-mb 8]
//
// DATASET has one folder per category holding its .pcd views, directly or
// in instance folders (Washington RGB-D Object Dataset and `engram datagen`
// layout). Views are sent as their PCD files, in bundles of at most
// --batch-mb of JSON (each bundle all or nothing). Exit 0 on success, 1 when
// the server says no, 2 for bad arguments, 4 when it does not answer.
#include <cstdio>
#include <filesystem>

#include "clients/cpp/examples/example_util.h"

using namespace engram;

int main(int argc, char** argv) {
  StatusOr<examples::CommandLine> cl = examples::ParseCommandLine(argc, argv);
  if (!cl.ok() || cl->positional.size() != 1) {
    std::fprintf(stderr,
                 "%s\nusage: batch_import [--url URL] [--token T] "
                 "[--batch-mb MB] DATASET\n",
                 cl.ok() ? "" : cl.status().ToString().c_str());
    return 2;
  }
  const double batch_mb =
      std::atof(cl->Option("batch-mb").value_or("8").c_str());
  if (!(batch_mb > 0)) {
    std::fprintf(stderr, "batch_import: --batch-mb must be positive\n");
    return 2;
  }
  const size_t batch_bytes = static_cast<size_t>(batch_mb * 1e6);
  namespace fs = std::filesystem;
  std::vector<std::string> categories;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(cl->positional[0], ec)) {
    if (e.is_directory()) categories.push_back(e.path().filename().string());
  }
  if (ec || categories.empty()) {
    std::fprintf(stderr, "batch_import: %s: no category folder\n",
                 cl->positional[0].c_str());
    return 2;
  }
  std::sort(categories.begin(), categories.end());

  client::Client engram(cl->client);
  api::Json bundle;
  size_t bytes = 0, requests = 0, views = 0, new_categories = 0;
  auto flush = [&]() -> Status {
    if (bundle.is_null() || bundle["views"].empty()) return OkStatus();
    ASSIGN_OR_RETURN(api::Json out, engram.Import(bundle));
    ++requests;
    views += out.value("views", size_t{0});
    new_categories += out.value("new_categories", size_t{0});
    bundle = nullptr;
    bytes = 0;
    return OkStatus();
  };
  for (const std::string& category : categories) {
    for (const std::string& path : examples::PcdFiles(
             (fs::path(cl->positional[0]) / category).string())) {
      StatusOr<api::WireCloud> cloud = examples::PcdCloud(path, "camera");
      if (!cloud.ok()) return examples::Fail("batch_import", cloud.status());
      api::Json view = {
          {"category", category},
          {"cloud", api::EncodeCloud(*cloud, api::CloudEncoding::kPcd)}};
      const size_t size = view.dump().size();
      if (bytes > 0 && bytes + size > batch_bytes) {
        if (Status s = flush(); !s.ok())
          return examples::Fail("batch_import", s);
      }
      if (bundle.is_null()) {
        bundle = {{"format", "engram-knowledge"},
                  {"version", 1},
                  {"views", api::Json::array()}};
      }
      bundle["views"].push_back(std::move(view));
      bytes += size;
    }
  }
  if (Status s = flush(); !s.ok()) return examples::Fail("batch_import", s);
  std::printf(
      "imported %zu views of %zu categories (%zu new) in %zu requests\n", views,
      categories.size(), new_categories, requests);
  return 0;
}
