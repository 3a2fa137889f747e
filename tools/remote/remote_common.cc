#include "tools/remote/remote_common.h"

#include <cmath>
#include <cstdio>
#include <fstream>

#include "perception/cloud_io.h"

namespace engram::tools::remote {

void PrintError(const Context& ctx, const Failure& f, const std::string& what) {
  if (ctx.options.json) {
    Json e = {{"error",
               {{"code", std::string(StatusCodeName(f.status.code()))},
                {"message", f.status.message()}}}};
    if (f.http_status > 0) e["http_status"] = f.http_status;
    if (!what.empty()) e["file"] = what;
    std::fprintf(stderr, "%s\n", e.dump().c_str());
    return;
  }
  std::string where = what.empty() ? "" : what + ": ";
  if (f.http_status > 0) {
    std::fprintf(stderr, "engram %s: %sserver answered %d %s: %s\n",
                 ctx.command.c_str(), where.c_str(), f.http_status,
                 std::string(StatusCodeName(f.status.code())).c_str(),
                 f.status.message().c_str());
  } else {
    std::fprintf(stderr, "engram %s: %s%s\n", ctx.command.c_str(),
                 where.c_str(), f.status.ToString().c_str());
  }
}

int Report(const Context& ctx, const Failure& f, const std::string& what) {
  PrintError(ctx, f, what);
  return f.exit_code;
}

Failure BadAnswer(const Status& s) {
  return {kExitServerError, DataLossError("unexpected answer: " + s.message()),
          0};
}

std::optional<Failure> ClassifyFailure(const Context& ctx, const Status& status,
                                       Json* json) {
  const client::RawResponse& res = ctx.client->last_exchange().response;
  if (res.status == 0) {
    // No answer; or the client refused the request before sending it.
    return Failure{status.code() == StatusCode::kUnavailable ? kExitUnreachable
                                                             : kExitFailure,
                   status, 0};
  }
  if (res.status < 200 || res.status >= 300) {
    return Failure{kExitServerError, status, res.status};
  }
  // 2xx: either not JSON at all (the client's DataLoss), or JSON that the
  // typed parse refused.
  StatusOr<Json> parsed = api::ParseJson(res.body);
  if (!parsed.ok()) return Failure{kExitServerError, status, res.status};
  *json = *std::move(parsed);
  return std::nullopt;
}

Json LastAnswerJson(const Context& ctx) {
  StatusOr<Json> parsed =
      api::ParseJson(ctx.client->last_exchange().response.body);
  return parsed.ok() ? *std::move(parsed) : Json();
}

StatusOr<api::WireCloud> LoadCloud(const std::string& path,
                                   const std::string& frame) {
  ASSIGN_OR_RETURN(perception::CloudReadResult read,
                   perception::ReadPointCloudFile(path));
  api::WireCloud w;
  w.frame = frame;
  w.points.reserve(read.cloud.size());
  for (const auto& p : read.cloud.points) {
    w.points.push_back({p.x(), p.y(), p.z()});
  }
  w.colors = read.cloud.colors;
  return w;
}

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

std::string Vec(const api::Vec3& v, int digits) {
  return Fixed(v[0], digits) + " " + Fixed(v[1], digits) + " " +
         Fixed(v[2], digits);
}

Parsed ParseFlags(Context& ctx, const char* usage,
                  const std::vector<std::string>& args,
                  std::set<std::string> value_flags) {
  value_flags.insert("frame");
  Parsed p;
  auto flags = Flags::Parse(args, value_flags, {"help", "json"});
  if (!flags.ok()) {
    std::fprintf(stderr, "engram %s: %s\n%s", ctx.command.c_str(),
                 flags.status().message().c_str(), usage);
    p.exit = kExitUsage;
    return p;
  }
  if (flags->Has("help")) {
    std::fputs(usage, stdout);
    p.exit = kExitOk;
    return p;
  }
  if (flags->Has("json")) ctx.options.json = true;
  p.flags = std::move(*flags);
  return p;
}

int UsageError(const Context& ctx, const std::string& why, const char* usage) {
  std::fprintf(stderr, "engram %s: %s\n%s", ctx.command.c_str(), why.c_str(),
               usage);
  return kExitUsage;
}

StatusOr<std::optional<api::Vec3>> OptionalVec(const Flags& flags,
                                               const std::string& name) {
  if (!flags.Has(name)) return std::optional<api::Vec3>();
  ASSIGN_OR_RETURN(std::vector<double> v, flags.GetDoubles(name, 3));
  return std::optional<api::Vec3>(api::Vec3{v[0], v[1], v[2]});
}

StatusOr<std::optional<api::Vec3>> TableNormal(const Flags& flags) {
  ASSIGN_OR_RETURN(std::optional<api::Vec3> n,
                   OptionalVec(flags, "table-normal"));
  if (n && std::sqrt((*n)[0] * (*n)[0] + (*n)[1] * (*n)[1] +
                     (*n)[2] * (*n)[2]) < 1e-9) {
    return InvalidArgumentError("--table-normal: must not be zero");
  }
  return n;
}

void PrintJson(const Json& j) { std::printf("%s\n", j.dump(2).c_str()); }

std::optional<api::WireWorkspace> GraspWorkspace(
    const std::optional<api::Vec3>& base, double reach,
    const std::optional<api::Vec3>& box_min,
    const std::optional<api::Vec3>& box_max) {
  if (!base.has_value() && !box_min.has_value()) return std::nullopt;
  api::WireWorkspace w;
  w.base = base;
  w.max_reach = reach;
  w.box_min = box_min;
  w.box_max = box_max;
  return w;
}

bool WriteTextFile(const std::string& path, const std::string& text) {
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  file << text;
  file.close();
  return static_cast<bool>(file);
}

}  // namespace engram::tools::remote
