#include "tools/knowledge_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

namespace engram::tools {

using nlohmann::json;

json VectorJson(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

json PoseJson(const perception::Pose& pose) {
  const auto q = perception::QuaternionXyzw(pose.orientation);
  return {{"position", VectorJson(pose.position)},
          {"orientation_xyzw", {q[0], q[1], q[2], q[3]}}};
}

namespace {

constexpr const char* kFormat = "engram-knowledge";
constexpr int kVersion = 1;

StatusOr<Eigen::Vector3d> ReadVector3(const json& j, const std::string& name) {
  if (!j.is_array() || j.size() != 3) {
    return DataLossError(name + " is not 3 numbers");
  }
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    if (!j[static_cast<size_t>(i)].is_number()) {
      return DataLossError(name + " is not 3 numbers");
    }
    v[i] = j[static_cast<size_t>(i)].get<double>();
  }
  return v;
}

json EncodeKnowledge(const Knowledge& k) {
  json out;
  out["format"] = kFormat;
  out["version"] = kVersion;
  out["good"] = {{"bins", k.good.bins},
                 {"sign_rule", std::string(SignRuleName(k.good.sign_rule))}};
  json categories = json::array();
  for (const auto& c : k.categories.ExportState()) {
    categories.push_back({{"name", c.name},
                          {"views", c.views},
                          {"accumulators", c.accumulators}});
  }
  out["category_model"] = {
      {"count_mode",
       std::string(models::CountModeName(k.categories.params().count_mode))},
      {"scaled_mass", k.categories.params().scaled_mass},
      {"categories", categories}};
  // The memory keeps no copy for export by design (it is a search
  // structure); the file keeps the descriptors beside it.
  out["affordance_memory"] = {
      {"unknown_threshold", k.affordances.params().unknown_threshold},
      {"next_id", k.next_instance}};
  json templates = json::array();
  for (const auto& [id, t] : k.grasps.List()) {
    const auto pose = perception::PoseToArray(t.X_TG);
    templates.push_back({{"id", id},
                         {"affordance", t.affordance},
                         {"spin_image", t.spin_image},
                         {"radius", t.radius},
                         {"key_point_T", VectorJson(t.key_point_T)},
                         {"key_normal_T", VectorJson(t.key_normal_T)},
                         {"X_TG", pose},
                         {"feature_variance", t.feature_variance},
                         {"view_descriptor", t.view_descriptor},
                         {"spin_image_width", t.spin_image_width},
                         {"support_length", t.support_length}});
  }
  out["grasp_memory"] = {{"next_id", k.next_template},
                         {"templates", templates}};
  return out;
}

StatusOr<LoadedFile> DecodeKnowledge(const json& in) {
  if (!in.is_object() || in.value("format", "") != kFormat) {
    return DataLossError("not an engram knowledge file");
  }
  if (in.value("version", 0) != kVersion) {
    return DataLossError("unsupported knowledge file version " +
                         std::to_string(in.value("version", 0)));
  }
  LoadedFile file;
  Knowledge& k = file.knowledge;
  const json& good = in.at("good");
  k.good.bins = good.at("bins").get<int>();
  auto rule =
      perception::ParseSignRule(good.at("sign_rule").get<std::string>());
  if (!rule.ok())
    return DataLossError("good.sign_rule: " + rule.status().message());
  k.good.sign_rule = *rule;

  const json& cm = in.at("category_model");
  models::CategoryModelParams cparams;
  auto mode = models::ParseCountMode(cm.at("count_mode").get<std::string>());
  if (!mode.ok()) {
    return DataLossError("category_model.count_mode: " +
                         mode.status().message());
  }
  cparams.count_mode = *mode;
  cparams.scaled_mass = cm.at("scaled_mass").get<double>();
  std::vector<models::CategoryModel::CategoryState> state;
  for (const json& c : cm.at("categories")) {
    state.push_back({c.at("name").get<std::string>(),
                     c.at("views").get<uint64_t>(),
                     c.at("accumulators").get<std::vector<double>>()});
  }
  auto model = models::CategoryModel::FromState(cparams, state);
  if (!model.ok()) {
    return DataLossError("category_model: " + model.status().message());
  }
  k.categories = std::move(*model);

  const json& am = in.at("affordance_memory");
  models::AffordanceParams aparams;
  aparams.unknown_threshold = am.at("unknown_threshold").get<double>();
  if (!models::ValidateParams(aparams).ok()) {
    return DataLossError("affordance_memory.unknown_threshold is invalid");
  }
  k.affordances = models::AffordanceMemory(aparams);
  k.next_instance = am.at("next_id").get<int64_t>();
  if (am.contains("instances")) file.affordance_instances = am.at("instances");
  for (const json& i : file.affordance_instances) {
    const Status taught = k.affordances.Teach(
        i.at("id").get<int64_t>(), i.at("affordance").get<std::string>(),
        i.at("descriptor").get<std::vector<float>>());
    if (!taught.ok()) {
      return DataLossError("affordance_memory instance: " + taught.message());
    }
  }

  const json& gm = in.at("grasp_memory");
  k.next_template = gm.at("next_id").get<int64_t>();
  for (const json& t : gm.at("templates")) {
    models::GraspTemplate g;
    g.affordance = t.at("affordance").get<std::string>();
    g.spin_image = t.at("spin_image").get<std::vector<float>>();
    g.radius = t.at("radius").get<double>();
    ASSIGN_OR_RETURN(g.key_point_T, ReadVector3(t.at("key_point_T"),
                                                "grasp template key_point_T"));
    ASSIGN_OR_RETURN(
        g.key_normal_T,
        ReadVector3(t.at("key_normal_T"), "grasp template key_normal_T"));
    auto pose =
        perception::PoseFromArray(t.at("X_TG").get<std::vector<double>>());
    if (!pose.ok()) {
      return DataLossError("grasp template X_TG: " + pose.status().message());
    }
    g.X_TG = *pose;
    g.feature_variance = t.at("feature_variance").get<std::vector<double>>();
    g.view_descriptor = t.at("view_descriptor").get<std::vector<float>>();
    g.spin_image_width = t.at("spin_image_width").get<int>();
    g.support_length = t.at("support_length").get<double>();
    const Status added = k.grasps.Add(t.at("id").get<int64_t>(), std::move(g));
    if (!added.ok()) return DataLossError("grasp template: " + added.message());
  }
  return file;
}

}  // namespace

// A file that does not exist is empty knowledge (with `defaults`).
StatusOr<LoadedFile> LoadKnowledge(const std::string& path, bool must_exist,
                                   const Flags& flags) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (must_exist) {
      return NotFoundError(path +
                           ": no knowledge file (teach something first)");
    }
    LoadedFile file;
    // A new file takes its settings from the flags.
    models::CategoryModelParams cparams;
    if (auto mode = flags.Get("count-mode")) {
      ASSIGN_OR_RETURN(cparams.count_mode, models::ParseCountMode(*mode));
    }
    ASSIGN_OR_RETURN(cparams.scaled_mass,
                     flags.GetDouble("scaled-mass", cparams.scaled_mass));
    RETURN_IF_ERROR(models::ValidateParams(cparams));
    file.knowledge.categories = models::CategoryModel(cparams);
    models::AffordanceParams aparams;
    ASSIGN_OR_RETURN(
        aparams.unknown_threshold,
        flags.GetDouble("unknown-threshold", aparams.unknown_threshold));
    RETURN_IF_ERROR(models::ValidateParams(aparams));
    file.knowledge.affordances = models::AffordanceMemory(aparams);
    ASSIGN_OR_RETURN(long long bins, flags.GetInt("bins", 15));
    if (bins < 1 || bins > perception::kMaxGoodBins) {
      return InvalidArgumentError("--bins must be in 1.." +
                                  std::to_string(perception::kMaxGoodBins));
    }
    file.knowledge.good.bins = static_cast<int>(bins);
    return file;
  }
  std::stringstream bytes;
  bytes << in.rdbuf();
  json parsed = json::parse(bytes.str(), nullptr, /*allow_exceptions=*/false);
  if (parsed.is_discarded()) {
    return DataLossError(path + ": not valid JSON");
  }
  try {
    auto file = DecodeKnowledge(parsed);
    if (!file.ok()) return file.status().WithContext(path);
    return file;
  } catch (const json::exception& e) {
    // A field of the wrong type or missing: the file is damaged.
    return DataLossError(path + ": " + e.what());
  }
}

// Writes to a temporary file, syncs it and renames it over `path`, so a
// crash leaves either the old or the new knowledge, never half of one.
Status SaveKnowledge(const std::string& path, const LoadedFile& file) {
  json out = EncodeKnowledge(file.knowledge);
  out["affordance_memory"]["instances"] = file.affordance_instances;
  const std::string text = out.dump() + "\n";
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) {
    return UnavailableError(tmp + ": " + std::strerror(errno));
  }
  size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(fd, text.data() + written, text.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string why = std::strerror(errno);
      ::close(fd);
      return UnavailableError(tmp + ": " + why);
    }
    written += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    return UnavailableError(tmp + ": " + std::strerror(errno));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    return UnavailableError(path + ": " + std::strerror(errno));
  }
  return OkStatus();
}

}  // namespace engram::tools
