// Small helpers shared by the C++ client examples: the command line
// (--url, --token, with $ENGRAM_URL and $ENGRAM_TOKEN as defaults, and
// --timeout in seconds for each request), reading
// a PCD file as a cloud the server parses, and listing PCD files. They use
// only the client library and the standard library, as a robot's own node
// would. Not thread-safe (examples are single-threaded).
#ifndef ENGRAM_CLIENTS_CPP_EXAMPLES_EXAMPLE_UTIL_H_
#define ENGRAM_CLIENTS_CPP_EXAMPLES_EXAMPLE_UTIL_H_

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "api/cloud.h"
#include "clients/cpp/engram_client.h"
#include "common/status.h"

namespace engram::examples {

struct CommandLine {
  client::ClientOptions client;
  std::vector<std::string> positional;
  std::vector<std::pair<std::string, std::string>> options;

  std::optional<std::string> Option(const std::string& name) const {
    for (const auto& [k, v] : options) {
      if (k == name) return v;
    }
    return std::nullopt;
  }
};

/// Parses `--url URL --token T --timeout S --NAME VALUE ... POSITIONAL...`.
/// Returns InvalidArgument for a URL that is not http://HOST[:PORT], a
/// timeout that is not a positive number of seconds, or an option without a
/// value. Clouds go as PCD files (the server parses them).
inline StatusOr<CommandLine> ParseCommandLine(int argc, char** argv) {
  CommandLine c;
  const char* url_env = std::getenv("ENGRAM_URL");
  const char* token_env = std::getenv("ENGRAM_TOKEN");
  std::string url = url_env != nullptr ? url_env : "http://127.0.0.1:8080";
  c.client.token = token_env != nullptr ? token_env : "";
  c.client.encoding = api::CloudEncoding::kPcd;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("--", 0) != 0) {
      c.positional.push_back(a);
      continue;
    }
    if (i + 1 >= argc) return InvalidArgumentError(a + ": needs a value");
    const std::string v = argv[++i];
    if (a == "--url") {
      url = v;
    } else if (a == "--token") {
      c.client.token = v;
    } else if (a == "--timeout") {
      char* end = nullptr;
      const double seconds = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end != '\0' || !(seconds > 0) ||
          seconds > 86400) {
        return InvalidArgumentError("--timeout: '" + v +
                                    "' is not a number of seconds in (0, "
                                    "86400]");
      }
      c.client.timeout_ms = static_cast<int>(seconds * 1000);
    } else {
      c.options.emplace_back(a.substr(2), v);
    }
  }
  const std::string scheme = "http://";
  if (url.rfind(scheme, 0) != 0) {
    return InvalidArgumentError("--url: '" + url + "' is not http://HOST:PORT");
  }
  std::string rest = url.substr(scheme.size());
  while (!rest.empty() && rest.back() == '/') rest.pop_back();
  const size_t colon = rest.rfind(':');
  c.client.host = rest.substr(0, colon);
  if (colon != std::string::npos) {
    c.client.port = std::atoi(rest.substr(colon + 1).c_str());
  }
  if (c.client.host.empty() || c.client.port <= 0 || c.client.port > 65535) {
    return InvalidArgumentError("--url: '" + url + "' is not http://HOST:PORT");
  }
  return c;
}

/// The file's bytes as a "pcd" cloud in `frame`; NotFound if unreadable.
inline StatusOr<api::WireCloud> PcdCloud(const std::string& path,
                                         const std::string& frame) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError(path + ": cannot read");
  std::ostringstream bytes;
  bytes << in.rdbuf();
  api::WireCloud w;
  w.frame = frame;
  w.encoding = api::CloudEncoding::kPcd;
  w.pcd = bytes.str();
  return w;
}

/// Every .pcd file under `folder`, sorted by path.
inline std::vector<std::string> PcdFiles(const std::string& folder) {
  std::vector<std::string> out;
  std::error_code ec;
  for (auto it = std::filesystem::recursive_directory_iterator(folder, ec);
       !ec && it != std::filesystem::recursive_directory_iterator();
       it.increment(ec)) {
    if (it->is_regular_file() && it->path().extension() == ".pcd") {
      out.push_back(it->path().string());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// Prints the error and returns the example's exit code for it: 1 when
/// the server answered, 4 when there was no answer.
inline int Fail(const char* example, const Status& s) {
  std::fprintf(stderr, "%s: %s\n", example, s.ToString().c_str());
  return s.code() == StatusCode::kUnavailable ? 4 : 1;
}

}  // namespace engram::examples

#endif  // ENGRAM_CLIENTS_CPP_EXAMPLES_EXAMPLE_UTIL_H_
