#include "common/flags.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace engram {

StatusOr<double> ParseDouble(const std::string& text) {
  if (text.empty()) return InvalidArgumentError("empty number");
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || errno == ERANGE ||
      !std::isfinite(v)) {
    return InvalidArgumentError("'" + text + "' is not a finite number");
  }
  return v;
}

StatusOr<long long> ParseInt(const std::string& text) {
  if (text.empty()) return InvalidArgumentError("empty integer");
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (end != text.c_str() + text.size() || errno == ERANGE) {
    return InvalidArgumentError("'" + text + "' is not an integer");
  }
  return v;
}

std::vector<std::string> SplitCommaList(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

StatusOr<Flags> Flags::Parse(const std::vector<std::string>& args,
                             const std::set<std::string>& value_flags,
                             const std::set<std::string>& bool_flags) {
  Flags flags;
  bool only_positional = false;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (only_positional || arg.size() < 3 || arg.compare(0, 2, "--") != 0) {
      if (arg == "--") {
        only_positional = true;
        continue;
      }
      flags.positional_.push_back(arg);
      continue;
    }
    std::string name = arg.substr(2);
    std::optional<std::string> value;
    const size_t eq = name.find('=');
    if (eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    if (bool_flags.count(name)) {
      if (value && *value != "true" && *value != "false") {
        return InvalidArgumentError("--" + name + " takes no value");
      }
      if (!value || *value == "true") flags.values_[name].push_back("true");
      continue;
    }
    if (!value_flags.count(name)) {
      return InvalidArgumentError("unknown flag --" + name);
    }
    if (!value) {
      if (i + 1 >= args.size()) {
        return InvalidArgumentError("--" + name + " needs a value");
      }
      value = args[++i];
    }
    flags.values_[name].push_back(*value);
  }
  return flags;
}

std::optional<std::string> Flags::Get(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end() || it->second.empty()) return std::nullopt;
  return it->second.back();
}

std::vector<std::string> Flags::GetAll(const std::string& name) const {
  auto it = values_.find(name);
  return it == values_.end() ? std::vector<std::string>{} : it->second;
}

std::string Flags::GetOr(const std::string& name,
                         const std::string& fallback) const {
  auto v = Get(name);
  return v ? *v : fallback;
}

StatusOr<long long> Flags::GetInt(const std::string& name,
                                  long long fallback) const {
  auto v = Get(name);
  if (!v) return fallback;
  auto parsed = ParseInt(*v);
  if (!parsed.ok()) return parsed.status().WithContext("--" + name);
  return parsed;
}

StatusOr<double> Flags::GetDouble(const std::string& name,
                                  double fallback) const {
  auto v = Get(name);
  if (!v) return fallback;
  auto parsed = ParseDouble(*v);
  if (!parsed.ok()) return parsed.status().WithContext("--" + name);
  return parsed;
}

StatusOr<std::vector<double>> Flags::GetDoubles(const std::string& name,
                                                size_t n) const {
  auto v = Get(name);
  if (!v) return InvalidArgumentError("--" + name + " is required");
  std::vector<double> out;
  size_t start = 0;
  while (true) {
    const size_t comma = v->find(',', start);
    auto parsed = ParseDouble(v->substr(start, comma - start));
    if (!parsed.ok()) return parsed.status().WithContext("--" + name);
    out.push_back(*parsed);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (out.size() != n) {
    return InvalidArgumentError("--" + name + " needs " + std::to_string(n) +
                                " comma-separated numbers, got " +
                                std::to_string(out.size()));
  }
  return out;
}

}  // namespace engram
