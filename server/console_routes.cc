// The web console's files (docs/web.md): Vite's index.html and its hashed
// assets/, served from HttpOptions::web_root without a token.
#include <filesystem>
#include <fstream>
#include <sstream>

#include "server/http_server.h"
#include "server/routes.h"

namespace engram::server {
namespace {

using api::RouteId;

// Content types for what a Vite build emits.
const char* WebContentType(const std::string& file) {
  const size_t dot = file.rfind('.');
  const std::string ext = dot == std::string::npos ? "" : file.substr(dot + 1);
  if (ext == "html") return "text/html; charset=utf-8";
  if (ext == "js" || ext == "mjs") return "text/javascript; charset=utf-8";
  if (ext == "css") return "text/css; charset=utf-8";
  if (ext == "svg") return "image/svg+xml";
  if (ext == "png") return "image/png";
  if (ext == "ico") return "image/x-icon";
  if (ext == "json" || ext == "map") return "application/json";
  if (ext == "woff2") return "font/woff2";
  return "application/octet-stream";
}

// A regular file's bytes; nullopt for anything else (missing, a folder).
std::optional<std::string> ReadWholeFile(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

void AddConsoleHandlers(const RouteContext& c, HandlerMap* handlers) {
  const std::string web_root = c.options->web_root;
  const HandlerAdder add(handlers);

  add(RouteId::kConsoleIndex,
      [web_root](const HttpRequest&, const Principal&) -> StatusOr<Reply> {
        std::optional<std::string> index =
            ReadWholeFile(web_root + "/index.html");
        if (!index) {
          return Reply{
              404,
              "engramd: the web console is not built (no index.html in '" +
                  web_root +
                  "').\nBuild it with scripts/build.sh (needs node and npm; "
                  "see docs/web.md), or start engramd with --web-root DIR.\n"
                  "The API is served as usual: docs/api.md.\n",
              "text/plain; charset=utf-8"};
        }
        return Reply{200, *std::move(index), "text/html; charset=utf-8"};
      });
  add(RouteId::kConsoleAsset,
      [web_root](const HttpRequest& req, const Principal&) -> StatusOr<Reply> {
        const std::string& file = req.param(0);
        std::optional<std::string> bytes;
        if (file.find("..") == std::string::npos) {
          bytes = ReadWholeFile(web_root + "/assets/" + file);
        }
        if (!bytes) return NotFoundError("no console asset '" + file + "'");
        return Reply{200, *std::move(bytes), WebContentType(file)};
      });
}

}  // namespace engram::server
