#include "perception/ply_header.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

namespace engram::perception {
namespace {

constexpr size_t kMaxHeaderBytes = 64 * 1024;

// 0, 1, 2 for the red, green and blue channels (PCL also reads them as
// diffuse_red, ...); -1 for anything else.
int Channel(const std::string& name) {
  std::string_view n(name);
  if (n.substr(0, 8) == "diffuse_") n.remove_prefix(8);
  if (n == "red") return 0;
  if (n == "green") return 1;
  if (n == "blue") return 2;
  return -1;
}

Status CheckVertex(const std::vector<std::string>& properties) {
  for (const char* axis : {"x", "y", "z"}) {
    bool found = false;
    for (const std::string& p : properties) found = found || p == axis;
    if (!found) {
      return InvalidArgumentError(std::string("PLY header: no vertex ") + axis);
    }
  }
  std::vector<int> channels;
  for (const std::string& p : properties) {
    if (Channel(p) >= 0) channels.push_back(Channel(p));
  }
  if (!channels.empty() && channels != std::vector<int>{0, 1, 2}) {
    return InvalidArgumentError(
        "PLY header: vertex colours must be red, green, blue, in that order");
  }
  return OkStatus();
}

}  // namespace

Status CheckPlyHeader(std::string_view head) {
  if (head.substr(0, 4) != "ply\n" && head.substr(0, 5) != "ply\r\n") {
    return InvalidArgumentError("not a PLY file (no 'ply' line)");
  }
  bool in_vertex = false, saw_vertex = false;
  std::vector<std::string> vertex_properties;
  size_t pos = 0;
  while (pos < head.size() && pos < kMaxHeaderBytes) {
    size_t end = head.find('\n', pos);
    if (end == std::string_view::npos) break;
    std::istringstream line{std::string(head.substr(pos, end - pos))};
    pos = end + 1;
    std::string key;
    line >> key;
    if (key == "end_header") {
      if (!saw_vertex) return OkStatus();  // PCL refuses it on its own
      return CheckVertex(vertex_properties);
    }
    if (key == "element") {
      std::string name;
      line >> name;
      in_vertex = name == "vertex";
      saw_vertex = saw_vertex || in_vertex;
    } else if (key == "property" && in_vertex) {
      std::vector<std::string> words;
      for (std::string w; line >> w;) words.push_back(w);
      if (!words.empty()) vertex_properties.push_back(words.back());
    }
  }
  return InvalidArgumentError("PLY header: no end_header in the first " +
                              std::to_string(kMaxHeaderBytes) + " bytes");
}

Status CheckPlyFileHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return NotFoundError("cannot open: " + std::string(std::strerror(errno)));
  }
  std::string head(kMaxHeaderBytes, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(in.gcount()));
  return CheckPlyHeader(head);
}

}  // namespace engram::perception
