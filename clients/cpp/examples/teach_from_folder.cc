// teach_from_folder: teach a category from a folder of PCD views with the C++
// client, then ask about other views.
//
//   export ENGRAM_URL=http://127.0.0.1:8080 ENGRAM_TOKEN=<teacher token>
//   engram_example_teach_from_folder mug path/to/mug_views/ other_view.pcd
//
// Every .pcd under FOLDER (sorted) is taught as a view of CATEGORY; each
// further FILE is then recognised. Exit 0 on success, 1 when the server says
// no, 2 for bad arguments, 4 when the server does not answer.
#include <cstdio>

#include "clients/cpp/examples/example_util.h"

using namespace engram;

int main(int argc, char** argv) {
  StatusOr<examples::CommandLine> cl = examples::ParseCommandLine(argc, argv);
  if (!cl.ok() || cl->positional.size() < 2) {
    std::fprintf(stderr,
                 "%s\nusage: teach_from_folder [--url URL] [--token T] "
                 "CATEGORY FOLDER [ASK.pcd...]\n",
                 cl.ok() ? "" : cl.status().ToString().c_str());
    return 2;
  }
  const std::string category = cl->positional[0];
  const std::vector<std::string> views = examples::PcdFiles(cl->positional[1]);
  if (views.empty()) {
    std::fprintf(stderr, "teach_from_folder: %s: no .pcd file\n",
                 cl->positional[1].c_str());
    return 2;
  }
  client::Client engram(cl->client);
  for (const std::string& path : views) {
    api::TeachViewRequest teach;
    StatusOr<api::WireCloud> cloud = examples::PcdCloud(path, "camera");
    if (!cloud.ok()) return examples::Fail("teach_from_folder", cloud.status());
    teach.cloud = *std::move(cloud);
    StatusOr<api::TeachViewResponse> r = engram.TeachView(category, teach);
    if (!r.ok()) return examples::Fail("teach_from_folder", r.status());
    std::printf("%s: view %lld; %s has %llu views\n", path.c_str(),
                static_cast<long long>(r->view_id), r->category.c_str(),
                static_cast<unsigned long long>(r->category_views));
  }
  for (size_t i = 2; i < cl->positional.size(); ++i) {
    const std::string& path = cl->positional[i];
    api::RecognizeRequest ask;
    StatusOr<api::WireCloud> cloud = examples::PcdCloud(path, "camera");
    if (!cloud.ok()) return examples::Fail("teach_from_folder", cloud.status());
    ask.cloud = *std::move(cloud);
    ask.top = 3;
    StatusOr<api::RecognizeResponse> r = engram.Recognize(ask);
    if (!r.ok()) return examples::Fail("teach_from_folder", r.status());
    if (!r->category) {
      std::printf("%s: no category (%s)\n", path.c_str(), r->reason.c_str());
      continue;
    }
    // "Unknown" when the object is of no taught category; the confidence is
    // the probability that the answer is right.
    const std::string nearest =
        r->known || !r->nearest ? "" : "nearest " + *r->nearest + ", ";
    std::printf("%s: %s (%sconfidence %.3f, posterior %.3f); affordance %s\n",
                path.c_str(), r->category->c_str(), nearest.c_str(),
                r->confidence.value_or(0.0), r->scores.at(0).posterior,
                r->affordance.name.c_str());
  }
  return 0;
}
