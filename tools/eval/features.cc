#include "tools/eval/features.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include "common/hash.h"
#include "perception/baselines.h"
#include "perception/cloud_io.h"

namespace engram::eval {
namespace {

namespace fs = std::filesystem;

// The key of one file's entry in the cache: a hash of its bytes and its
// size, so a copy of a dataset shares the cache and an edited file is
// recomputed. Empty if the file cannot be read (then nothing is cached).
std::string FileKey(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  std::ostringstream bytes;
  bytes << in.rdbuf();
  const std::string data = bytes.str();
  std::ostringstream key;
  key << "fnv1a64 " << Fnv1a64(data) << " size " << data.size();
  return key.str();
}

// Cache layout: <dir>/<label>/<hex(hash(key))>.bin holding the key, then
// points_used and the values; a mismatching key is a miss.
fs::path CachePath(const std::string& dir, const DescriptorSpec& spec,
                   const std::string& key) {
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx",
                static_cast<unsigned long long>(Fnv1a64(key)));
  return fs::path(dir) / spec.Label() / (std::string(hex) + ".bin");
}

bool ReadCached(const fs::path& file, const std::string& key, Features& out) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return false;
  uint64_t key_size = 0, points = 0, n = 0;
  if (!in.read(reinterpret_cast<char*>(&key_size), sizeof(key_size)) ||
      key_size != key.size()) {
    return false;
  }
  std::string stored(key_size, '\0');
  if (!in.read(stored.data(), static_cast<std::streamsize>(key_size)) ||
      stored != key) {
    return false;
  }
  if (!in.read(reinterpret_cast<char*>(&points), sizeof(points)) ||
      !in.read(reinterpret_cast<char*>(&n), sizeof(n)) || n > 100'000'000) {
    return false;
  }
  out.values.resize(n);
  if (!in.read(reinterpret_cast<char*>(out.values.data()),
               static_cast<std::streamsize>(n * sizeof(float)))) {
    return false;
  }
  out.points_used = points;
  out.status = OkStatus();
  return true;
}

void WriteCached(const fs::path& file, const std::string& key,
                 const Features& f) {
  std::error_code ec;
  fs::create_directories(file.parent_path(), ec);
  const fs::path tmp =
      file.string() + ".tmp" +
      std::to_string(std::hash<std::thread::id>()(std::this_thread::get_id()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    const uint64_t key_size = key.size(), points = f.points_used,
                   n = f.values.size();
    out.write(reinterpret_cast<const char*>(&key_size), sizeof(key_size));
    out.write(key.data(), static_cast<std::streamsize>(key.size()));
    out.write(reinterpret_cast<const char*>(&points), sizeof(points));
    out.write(reinterpret_cast<const char*>(&n), sizeof(n));
    out.write(reinterpret_cast<const char*>(f.values.data()),
              static_cast<std::streamsize>(n * sizeof(float)));
    if (!out) return;  // a cache that cannot be written is only slower
  }
  fs::rename(tmp, file, ec);
}

Features Compute(const perception::PointCloud& cloud,
                 const DescriptorSpec& spec) {
  Features f;
  if (spec.kind == DescriptorKind::kColour) {
    f.values = perception::ColourHistogram(cloud, spec.colour);
    f.points_used = cloud.size();
    return f;
  }
  if (spec.kind == DescriptorKind::kGood) {
    auto good = perception::ComputeGood(cloud, spec.good);
    if (!good.ok()) {
      f.status = good.status();
      return f;
    }
    f.values = std::move(good->histogram);
    f.points_used = good->points_used;
    return f;
  }
  auto values = spec.kind == DescriptorKind::kEsf
                    ? perception::ComputeEsf(cloud)
                    : perception::ComputeVfh(cloud);
  if (!values.ok()) {
    f.status = values.status();
    return f;
  }
  f.values = *std::move(values);
  f.points_used = cloud.size();
  return f;
}

}  // namespace

std::string DescriptorSpec::Label() const {
  switch (kind) {
    case DescriptorKind::kEsf:
      return "esf";
    case DescriptorKind::kVfh:
      return "vfh";
    case DescriptorKind::kColour: {
      std::string label = "colour-" + perception::ColourParamsName(colour);
      std::replace(label.begin(), label.end(), ':', '-');
      return label;
    }
    case DescriptorKind::kGood:
      break;
  }
  return "good" + std::to_string(good.bins) + "-" +
         std::string(perception::SignRuleName(good.sign_rule));
}

StatusOr<DescriptorSpec> ParseDescriptorSpec(const std::string& text) {
  DescriptorSpec spec;
  if (text == "esf") {
    spec.kind = DescriptorKind::kEsf;
    return spec;
  }
  if (text == "vfh") {
    spec.kind = DescriptorKind::kVfh;
    return spec;
  }
  if (text.rfind("colour:", 0) == 0) {
    auto colour = perception::ParseColourParams(text.substr(7));
    if (!colour.ok()) {
      return InvalidArgumentError("descriptor '" + text +
                                  "': " + colour.status().message());
    }
    spec.kind = DescriptorKind::kColour;
    spec.colour = *colour;
    return spec;
  }
  std::vector<std::string> parts;
  std::stringstream in(text);
  std::string part;
  while (std::getline(in, part, ':')) parts.push_back(part);
  if (parts.empty() || parts[0] != "good" || parts.size() > 3) {
    return InvalidArgumentError(
        "descriptor '" + text +
        "': expected good[:BINS[:SIGN_RULE]], esf, vfh or "
        "colour:SPACE:BINS[:joint]");
  }
  if (parts.size() >= 2) {
    char* end = nullptr;
    const long bins = std::strtol(parts[1].c_str(), &end, 10);
    if (parts[1].empty() || *end != '\0' || bins < 1 ||
        bins > perception::kMaxGoodBins) {
      return InvalidArgumentError("descriptor '" + text +
                                  "': BINS must be an integer in 1.." +
                                  std::to_string(perception::kMaxGoodBins));
    }
    spec.good.bins = static_cast<int>(bins);
  }
  if (parts.size() == 3) {
    auto rule = perception::ParseSignRule(parts[2]);
    if (!rule.ok()) {
      return InvalidArgumentError("descriptor '" + text +
                                  "': " + rule.status().message());
    }
    spec.good.sign_rule = *rule;
  }
  return spec;
}

StatusOr<std::vector<FeatureStore>> ComputeFeatures(
    const std::vector<std::string>& paths,
    const std::vector<DescriptorSpec>& specs, const FeatureOptions& options) {
  if (options.threads < 1 || options.threads > 256) {
    return InvalidArgumentError("threads must be in 1..256");
  }
  if (!options.cache_dir.empty()) {
    std::error_code ec;
    fs::create_directories(options.cache_dir, ec);
    if (ec) {
      return InternalError("cache " + options.cache_dir + ": " + ec.message());
    }
  }
  std::vector<FeatureStore> out(specs.size(), FeatureStore(paths.size()));
  std::atomic<size_t> next{0}, done{0};
  std::mutex progress_mutex;
  auto worker = [&]() {
    while (true) {
      const size_t v = next.fetch_add(1);
      if (v >= paths.size()) return;
      const std::string key =
          options.cache_dir.empty() ? "" : FileKey(paths[v]);
      std::vector<size_t> missing;
      for (size_t s = 0; s < specs.size(); ++s) {
        if (key.empty() ||
            !ReadCached(CachePath(options.cache_dir, specs[s], key), key,
                        out[s][v])) {
          missing.push_back(s);
        }
      }
      if (!missing.empty()) {
        auto loaded = perception::ReadPointCloudFile(paths[v]);
        for (size_t s : missing) {
          if (!loaded.ok()) {
            out[s][v].status = loaded.status();
            continue;
          }
          out[s][v] = Compute(loaded->cloud, specs[s]);
          if (!key.empty() && out[s][v].status.ok()) {
            WriteCached(CachePath(options.cache_dir, specs[s], key), key,
                        out[s][v]);
          }
        }
      }
      const size_t d = done.fetch_add(1) + 1;
      if (options.progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        options.progress(d, paths.size());
      }
    }
  };
  std::vector<std::thread> threads;
  for (int t = 1; t < options.threads; ++t) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  return out;
}

}  // namespace engram::eval
