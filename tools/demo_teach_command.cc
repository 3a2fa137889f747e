// `engram demo-teach --server URL --token T`: the paper's first
// demonstration (docs/scenes.md, "The demonstrations") against a live
// engramd, step by step.
//   1. Prior knowledge from batch data: rendered views of the --prior
//      categories (tools/datagen) taught through the API, as a batch import
//      of labelled views would.
//   2. A sequence of generated table scenes (tools/datagen scene mode) with
//      objects of the prior and of the --new categories. Each scene is
//      posted as a robot's organized 640x480 cloud; for every object the
//      answer is compared with the ground truth; an object of a category
//      engram does not know yet is taught online by its TrackID, a wrong
//      answer is corrected by TrackID.
//   3. A summary: how the new categories are recognised in the scenes after
//      they were taught (--json prints it as JSON for tests).
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "api/cloud.h"
#include "api/scene_messages.h"
#include "clients/cpp/engram_client.h"
#include "common/flags.h"
#include "common/random.h"
#include "perception/cloud_io.h"
#include "tools/commands.h"
#include "tools/datagen/dataset.h"
#include "tools/datagen/household.h"

namespace engram::tools {
namespace {

namespace fs = std::filesystem;

constexpr const char* kDemoTeachUsage =
    "usage: engram demo-teach --server URL --token TOKEN [--robot NAME]\n"
    "                         [--prior CAT]... [--new CAT]... [--scenes N]\n"
    "                         [--seed S] [--views N] [--json]\n"
    "The paper's first demonstration against a live engramd: prior\n"
    "knowledge of the --prior categories (default can, cereal_box) from\n"
    "rendered batch views (--views per category, default 6), then --scenes\n"
    "generated table scenes (default 6) holding objects of the prior and the\n"
    "--new categories (default bowl, banana). Each scene is posted as robot\n"
    "NAME's (default demo) camera cloud; an object of a category engram does\n"
    "not know yet is taught by its TrackID, a wrong answer corrected by\n"
    "TrackID. The token must be a teacher's or an admin's. Prints every step\n"
    "and a summary (--json: the summary as JSON only).\n";

std::vector<std::string> SplitAll(const std::vector<std::string>& values) {
  std::vector<std::string> out;
  for (const std::string& v : values) {
    std::stringstream in(v);
    for (std::string item; std::getline(in, item, ',');) {
      if (!item.empty()) out.push_back(item);
    }
  }
  return out;
}

struct Tally {
  int asked = 0, right = 0;
};

// The answer's error message, or the status line.
std::string ErrorOf(const client::RawResponse& r) {
  StatusOr<api::Json> j = api::ParseJson(r.body);
  if (j.ok() && j->contains("error") && (*j)["error"].contains("message")) {
    return (*j)["error"]["message"].get<std::string>();
  }
  return "HTTP " + std::to_string(r.status);
}

class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/engram_demo_teach_XXXXXX";
    if (mkdtemp(tmpl) != nullptr) path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    if (!path_.empty()) fs::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace

int RunDemoTeach(const std::vector<std::string>& args) {
  auto flags = Flags::Parse(
      args,
      {"server", "token", "robot", "prior", "new", "scenes", "seed", "views"},
      {"json", "help"});
  if (!flags.ok()) {
    std::fprintf(stderr, "engram demo-teach: %s\n%s",
                 flags.status().message().c_str(), kDemoTeachUsage);
    return kExitUsage;
  }
  if (flags->Has("help")) {
    std::fputs(kDemoTeachUsage, stdout);
    return kExitOk;
  }
  const std::optional<std::string> url = flags->Get("server");
  if (!url) {
    std::fprintf(stderr, "engram demo-teach: --server is required\n%s",
                 kDemoTeachUsage);
    return kExitUsage;
  }
  StatusOr<ServerAddress> address = ParseServerUrl(*url);
  auto scenes = flags->GetInt("scenes", 6);
  auto seed = flags->GetInt("seed", 1);
  auto views = flags->GetInt("views", 6);
  if (!address.ok() || !scenes.ok() || *scenes < 1 || *scenes > 100 ||
      !seed.ok() || *seed < 0 || !views.ok() || *views < 1 || *views > 100) {
    std::fprintf(stderr, "engram demo-teach: %s\n%s",
                 !address.ok() ? address.status().message().c_str()
                               : "--scenes and --views must be 1 to 100, "
                                 "--seed a non-negative integer",
                 kDemoTeachUsage);
    return kExitUsage;
  }
  std::vector<std::string> prior = SplitAll(flags->GetAll("prior"));
  std::vector<std::string> fresh = SplitAll(flags->GetAll("new"));
  if (prior.empty()) prior = {"can", "cereal_box"};
  // Shapes unlike the prior ones: GOOD is scale-free, so a jar is a can to
  // it (docs/scenes.md).
  if (fresh.empty()) fresh = {"bowl", "banana"};
  const std::vector<std::string>& known = datagen::HouseholdCategories();
  for (const std::string& c : prior) {
    if (std::find(known.begin(), known.end(), c) == known.end()) {
      std::fprintf(stderr,
                   "engram demo-teach: --prior: unknown category "
                   "'%s'\n",
                   c.c_str());
      return kExitUsage;
    }
  }
  for (const std::string& c : fresh) {
    if (std::find(known.begin(), known.end(), c) == known.end()) {
      std::fprintf(stderr, "engram demo-teach: --new: unknown category '%s'\n",
                   c.c_str());
      return kExitUsage;
    }
  }
  const std::string robot = flags->GetOr("robot", "demo");
  const bool json_only = flags->Has("json");
  auto say = [json_only](const char* format, auto... values) {
    if (!json_only) std::printf(format, values...);
  };
  client::ClientOptions options;
  options.host = address->host;
  options.port = address->port;
  options.token = flags->GetOr("token", "");
  options.timeout_ms = 60000;
  client::Client server(options);
  if (StatusOr<api::Json> h = server.Health(); !h.ok()) {
    std::fprintf(stderr, "engram demo-teach: %s\n",
                 h.status().ToString().c_str());
    return kExitUnreachable;
  }

  // 1. Prior knowledge from batch data.
  say("== 1. prior knowledge: %lld rendered views of each of %zu categories\n",
      *views, prior.size());
  std::set<std::string> taught;  // categories the server knows
  for (const std::string& category : prior) {
    int done = 0;
    for (int instance = 0; done < *views; ++instance) {
      Rng rng = datagen::InstanceRng(static_cast<uint64_t>(*seed), category,
                                     1000 + instance);
      StatusOr<datagen::ObjectModel> model =
          datagen::MakeHouseholdObject(category, rng);
      if (!model.ok()) {
        std::fprintf(stderr, "engram demo-teach: %s\n",
                     model.status().ToString().c_str());
        return kExitFailure;
      }
      datagen::ViewDatasetParams params;
      StatusOr<std::vector<datagen::ObjectView>> rendered =
          datagen::RenderObjectViews(*model, 1, params, rng);
      if (!rendered.ok()) {
        std::fprintf(stderr, "engram demo-teach: %s\n",
                     rendered.status().ToString().c_str());
        return kExitFailure;
      }
      for (const datagen::ObjectView& v : *rendered) {
        if (done >= *views) break;
        api::TeachViewRequest teach;
        teach.cloud.frame = "camera";
        for (const auto& p : v.cloud.points) {
          teach.cloud.points.push_back({p.x(), p.y(), p.z()});
        }
        StatusOr<api::TeachViewResponse> r = server.TeachView(category, teach);
        if (!r.ok()) {
          std::fprintf(stderr, "engram demo-teach: teaching %s: %s\n",
                       category.c_str(), r.status().ToString().c_str());
          return kExitServerError;
        }
        ++done;
      }
    }
    taught.insert(category);
    say("   %-12s %d views (%s)\n", category.c_str(), done, "batch");
  }

  // 2. The scenes.
  TempDir dir;
  if (dir.path().empty()) {
    std::fprintf(stderr, "engram demo-teach: cannot make a temporary dir\n");
    return kExitFailure;
  }
  datagen::SceneDatasetParams scene_params;
  scene_params.seed = static_cast<uint64_t>(*seed);
  scene_params.scenes = static_cast<int>(*scenes);
  scene_params.min_objects = 3;
  scene_params.max_objects = 4;
  scene_params.categories = prior;
  scene_params.categories.insert(scene_params.categories.end(), fresh.begin(),
                                 fresh.end());
  if (StatusOr<datagen::DatasetStats> s =
          datagen::WriteSceneDataset(dir.path(), scene_params);
      !s.ok()) {
    std::fprintf(stderr, "engram demo-teach: %s\n",
                 s.status().ToString().c_str());
    return kExitFailure;
  }
  say("== 2. %lld scenes of %zu categories, posted as robot '%s'\n", *scenes,
      scene_params.categories.size(), robot.c_str());
  std::map<std::string, int> first_taught;  // new category -> scene
  std::map<std::string, Tally> after;       // recognition after teaching
  std::map<std::string, Tally> prior_tally;
  int online = 0, corrections = 0;
  nlohmann::json steps = nlohmann::json::array();
  for (int s = 1; s <= *scenes; ++s) {
    const std::string stem = dir.path() + "/scene_" + std::to_string(s);
    perception::CloudReadOptions read;
    read.keep_non_finite = true;
    StatusOr<perception::CloudReadResult> cloud =
        perception::ReadPointCloudFile(stem + ".pcd", read);
    std::ifstream truth_file(stem + ".json");
    const nlohmann::json truth =
        nlohmann::json::parse(truth_file, nullptr, false);
    if (!cloud.ok() || truth.is_discarded()) {
      std::fprintf(stderr, "engram demo-teach: cannot read scene %d\n", s);
      return kExitFailure;
    }
    std::map<uint32_t, std::string> category_of_label;
    for (const nlohmann::json& o : truth["objects"]) {
      category_of_label[o["label"].get<uint32_t>()] =
          o["category"].get<std::string>();
    }
    api::SceneRequest request;
    request.cloud.cloud.frame = "camera";
    for (const auto& p : cloud->cloud.points) {
      request.cloud.cloud.points.push_back({p.x(), p.y(), p.z()});
    }
    request.cloud.width = cloud->cloud.width;
    request.cloud.height = cloud->cloud.height;
    request.include_indices = true;
    StatusOr<client::RawResponse> posted = server.Send(
        "POST", "/v1/robots/" + client::EncodePathSegment(robot) + "/scenes",
        api::ToJson(request, api::CloudEncoding::kXyz32).dump());
    if (!posted.ok() || posted->status != 200) {
      std::fprintf(stderr, "engram demo-teach: scene %d: %s\n", s,
                   posted.ok() ? ErrorOf(*posted).c_str()
                               : posted.status().ToString().c_str());
      return posted.ok() ? kExitServerError : kExitUnreachable;
    }
    StatusOr<api::Json> answer = api::ParseJson(posted->body);
    if (!answer.ok()) return kExitServerError;
    say("-- scene %d: %zu objects on the table, %zu found\n", s,
        truth["objects"].size(), (*answer)["objects"].size());
    for (const api::Json& o : (*answer)["objects"]) {
      const int64_t track = o["track_id"].get<int64_t>();
      // The ground truth: the label most of the object's pixels carry.
      std::map<uint32_t, int> votes;
      for (int64_t i : o["indices"]) {
        ++votes[cloud->cloud.labels[static_cast<size_t>(i)]];
      }
      uint32_t label = 0;
      int best = 0;
      for (const auto& [l, n] : votes) {
        if (n > best) {
          best = n;
          label = l;
        }
      }
      auto it = category_of_label.find(label);
      if (it == category_of_label.end()) {
        say("   track %-3lld not an object of the ground truth (table?): "
            "skipped\n",
            static_cast<long long>(track));
        continue;
      }
      const std::string& truth_category = it->second;
      const std::string said =
          o["category"].is_string() ? o["category"].get<std::string>() : "";
      const double confidence =
          o["confidence"].is_number() ? o["confidence"].get<double>() : 0.0;
      const bool is_new =
          std::find(fresh.begin(), fresh.end(), truth_category) != fresh.end();
      std::string action = "ok";
      const std::string object_path = "/v1/robots/" +
                                      client::EncodePathSegment(robot) +
                                      "/objects/" + std::to_string(track);
      if (taught.count(truth_category) == 0) {
        action = "teach (new category)";
      } else if (said != truth_category) {
        action = "correct";
      }
      if (taught.count(truth_category) != 0) {
        Tally& t = is_new ? after[truth_category] : prior_tally[truth_category];
        ++t.asked;
        t.right += said == truth_category;
      }
      say("   track %-3lld is a %-10s engram: %-12s %.2f  -> %s\n",
          static_cast<long long>(track), truth_category.c_str(),
          said.empty() ? "(nothing)" : said.c_str(), confidence,
          action.c_str());
      if (action != "ok") {
        nlohmann::json body = {{"category", truth_category}};
        if (action == "correct") body["correction"] = true;
        StatusOr<client::RawResponse> r =
            server.Send("POST", object_path + "/category", body.dump());
        if (!r.ok() || r->status != 201) {
          std::fprintf(
              stderr, "engram demo-teach: teaching track %lld: %s\n",
              static_cast<long long>(track),
              r.ok() ? ErrorOf(*r).c_str() : r.status().ToString().c_str());
          return r.ok() ? kExitServerError : kExitUnreachable;
        }
        if (action == "correct") {
          ++corrections;
        } else {
          ++online;
          taught.insert(truth_category);
          first_taught[truth_category] = s;
        }
      }
      steps.push_back({{"scene", s},
                       {"track_id", track},
                       {"truth", truth_category},
                       {"answer", said},
                       {"confidence", confidence},
                       {"action", action}});
    }
  }

  // 3. Summary.
  nlohmann::json summary = {{"prior", prior},
                            {"new", fresh},
                            {"scenes", *scenes},
                            {"taught_online", online},
                            {"corrections", corrections},
                            {"steps", steps}};
  say("== 3. summary: %d objects taught online by TrackID, %d corrections\n",
      online, corrections);
  for (const std::string& c : fresh) {
    const Tally& t = after[c];
    summary["new_categories"][c] = {
        {"first_taught_in_scene", first_taught.count(c)
                                      ? nlohmann::json(first_taught[c])
                                      : nlohmann::json(nullptr)},
        {"asked_after", t.asked},
        {"right_after", t.right}};
    if (first_taught.count(c)) {
      say("   new   %-12s taught in scene %d; later recognised %d of %d\n",
          c.c_str(), first_taught[c], t.right, t.asked);
    } else {
      say("   new   %-12s never appeared\n", c.c_str());
    }
  }
  for (const std::string& c : prior) {
    const Tally& t = prior_tally[c];
    summary["prior_categories"][c] = {{"asked", t.asked}, {"right", t.right}};
    say("   prior %-12s recognised %d of %d\n", c.c_str(), t.right, t.asked);
  }
  if (json_only) std::printf("%s\n", summary.dump(2).c_str());
  return kExitOk;
}

}  // namespace engram::tools
