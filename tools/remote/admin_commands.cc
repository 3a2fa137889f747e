// The server-wide commands of remote mode: info (the server, the token's
// role, parameters and counts), export (the whole knowledge base as one
// JSON bundle) and import (add such a bundle).
#include <cstdio>
#include <fstream>
#include <sstream>

#include "tools/remote/remote_commands.h"

namespace engram::tools::remote {
namespace {

constexpr const char* kInfoUsage =
    "usage: engram --server URL info\n"
    "The server: version, who the token is, descriptor and learner\n"
    "parameters, limits and counts (GET /v1/info).\n";

constexpr const char* kExportUsage =
    "usage: engram --server URL export [--out FILE]\n"
    "The whole knowledge base (raw views, affordance instances, grasp\n"
    "templates) as one JSON bundle, to FILE or stdout (GET /v1/export).\n";

constexpr const char* kImportUsage =
    "usage: engram --server URL import FILE\n"
    "Adds a bundle written by `export` (views, affordance instances, grasp\n"
    "templates; all or nothing) to the server's knowledge (POST /v1/import).\n";

}  // namespace

int Info(Context& ctx, const Args& args) {
  Parsed p = ParseFlags(ctx, kInfoUsage, args, {});
  if (p.exit) return *p.exit;
  if (!p.flags->positional().empty()) {
    return UsageError(ctx, "takes no arguments", kInfoUsage);
  }
  return Show(ctx, Await(ctx, ctx.client->Info()), "", [&](const Json& b) {
    const Json principal = b.value("principal", Json::object());
    const Json params = b.value("parameters", Json::object());
    const Json counts = b.value("counts", Json::object());
    std::printf("%s %s at %s (database %s, auth %s)\n",
                b.value("name", std::string("?")).c_str(),
                b.value("version", std::string("?")).c_str(),
                ctx.options.url.c_str(),
                b.value("database", std::string("?")).c_str(),
                b.value("auth", std::string("?")).c_str());
    std::printf("you are %s (role %s)\n",
                principal.value("name", std::string("?")).c_str(),
                principal.value("role", std::string("?")).c_str());
    std::printf("parameters: %s\n", params.dump().c_str());
    std::printf("counts: %s\n", counts.dump().c_str());
  });
}

int Export(Context& ctx, const Args& args) {
  Parsed p = ParseFlags(ctx, kExportUsage, args, {"out"});
  if (p.exit) return *p.exit;
  const Flags& flags = *p.flags;
  if (!flags.positional().empty()) {
    return UsageError(ctx, "takes no FILE argument; use --out FILE",
                      kExportUsage);
  }
  StatusOr<Json> bundle = ctx.client->Export();
  if (!bundle.ok()) {
    Json unused;
    return Report(ctx,
                  ClassifyFailure(ctx, bundle.status(), &unused)
                      .value_or(BadAnswer(bundle.status())),
                  "");
  }
  // The bundle goes out byte for byte as the server wrote it.
  const std::string& text = ctx.client->last_exchange().response.body;
  const auto count = [&](const char* key) {
    const Json* v = api::Find(*bundle, key);
    return v != nullptr && v->is_array() ? v->size() : size_t{0};
  };
  const std::string summary = std::to_string(count("views")) + " views, " +
                              std::to_string(count("affordance_instances")) +
                              " affordance instances, " +
                              std::to_string(count("grasp_templates")) +
                              " grasp templates";
  if (!flags.Has("out")) {
    std::printf("%s\n", text.c_str());
    return kExitOk;
  }
  const std::string out = *flags.Get("out");
  if (!WriteTextFile(out, text)) {
    return Report(ctx, {kExitFailure, InternalError(out + ": cannot write"), 0},
                  "");
  }
  if (ctx.options.json) {
    PrintJson({{"file", out},
               {"views", count("views")},
               {"affordance_instances", count("affordance_instances")},
               {"grasp_templates", count("grasp_templates")}});
  } else {
    std::printf("exported %s to %s\n", summary.c_str(), out.c_str());
  }
  return kExitOk;
}

int Import(Context& ctx, const Args& args) {
  Parsed p = ParseFlags(ctx, kImportUsage, args, {});
  if (p.exit) return *p.exit;
  const Flags& flags = *p.flags;
  if (flags.positional().size() != 1) {
    return UsageError(ctx, "give exactly one FILE", kImportUsage);
  }
  const std::string& path = flags.positional()[0];
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return Report(ctx, {kExitFailure, NotFoundError(path + ": cannot read"), 0},
                  "");
  }
  std::stringstream text;
  text << in.rdbuf();
  StatusOr<Json> bundle = api::ParseJson(text.str());
  if (!bundle.ok()) {
    return Report(ctx,
                  {kExitFailure,
                   InvalidArgumentError(path + ": not a JSON bundle: " +
                                        bundle.status().message()),
                   0},
                  "");
  }
  return Show(ctx, Await(ctx, ctx.client->Import(*bundle)), path,
              [](const Json& b) {
                std::printf(
                    "imported %s views (%s new categories), %s affordance "
                    "instances, %s grasp templates\n",
                    b.value("views", Json()).dump().c_str(),
                    b.value("new_categories", Json()).dump().c_str(),
                    b.value("affordance_instances", Json()).dump().c_str(),
                    b.value("grasp_templates", Json()).dump().c_str());
              });
}

}  // namespace engram::tools::remote
