#include "server/auth.h"

#include <nettle/sha2.h>
#include <sys/random.h>

#include <cstdio>
#include <mutex>
#include <set>
#include <sstream>

#include "api/messages.h"
#include "common/check.h"
#include "common/names.h"

namespace engram::server {

std::string_view RoleName(Role role) {
  switch (role) {
    case Role::kReader:
      return "reader";
    case Role::kRobot:
      return "robot";
    case Role::kTeacher:
      return "teacher";
    case Role::kAdmin:
      return "admin";
  }
  return "reader";
}

StatusOr<Role> ParseRole(std::string_view name) {
  if (name == "reader") return Role::kReader;
  if (name == "robot") return Role::kRobot;
  if (name == "teacher") return Role::kTeacher;
  if (name == "admin") return Role::kAdmin;
  return InvalidArgumentError("role '" + std::string(name) +
                              "' is not one of admin, teacher, robot, reader");
}

bool Allows(Role role, Permission permission, bool robots_may_teach) {
  switch (permission) {
    case Permission::kAsk:
      return true;
    case Permission::kPlan:
      return role >= Role::kRobot;
    case Permission::kTeach:
      return role >= Role::kTeacher ||
             (role == Role::kRobot && robots_may_teach);
    case Permission::kTransfer:
      return role >= Role::kTeacher;
    case Permission::kAdmin:
      return role == Role::kAdmin;
  }
  return false;
}

std::string Sha256Hex(std::string_view bytes) {
  sha256_ctx ctx;
  sha256_init(&ctx);
  sha256_update(&ctx, bytes.size(),
                reinterpret_cast<const uint8_t*>(bytes.data()));
  uint8_t digest[SHA256_DIGEST_SIZE];
  sha256_digest(&ctx, SHA256_DIGEST_SIZE, digest);
  static const char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(2 * SHA256_DIGEST_SIZE);
  for (uint8_t b : digest) {
    out.push_back(kHex[b >> 4]);
    out.push_back(kHex[b & 15]);
  }
  return out;
}

StatusOr<std::string> GenerateTokenSecret() {
  uint8_t bytes[32];
  size_t got = 0;
  while (got < sizeof bytes) {
    const ssize_t n = getrandom(bytes + got, sizeof bytes - got, 0);
    if (n <= 0) return InternalError("getrandom failed");
    got += static_cast<size_t>(n);
  }
  static const char kHex[] = "0123456789abcdef";
  std::string out = "egt_";
  for (uint8_t b : bytes) {
    out.push_back(kHex[b >> 4]);
    out.push_back(kHex[b & 15]);
  }
  return out;
}

Status MayActAs(const Principal& who, const std::string& robot) {
  if (who.robots.empty()) return OkStatus();
  for (const std::string& r : who.robots) {
    if (r == robot) return OkStatus();
  }
  std::string list;
  for (const std::string& r : who.robots)
    list += (list.empty() ? "" : ", ") + r;
  return PermissionDeniedError("token '" + who.name + "' may act as " + list +
                               ", not as robot '" + robot + "'");
}

StatusOr<std::vector<TokenFileEntry>> ParseTokensFile(std::string_view text) {
  std::vector<TokenFileEntry> out;
  std::set<std::string> names, secrets;
  std::istringstream in{std::string(text)};
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream fields(line);
    std::string name, role, secret, robots, extra;
    if (!(fields >> name)) continue;
    const std::string where = "tokens file line " + std::to_string(number);
    if (!(fields >> role >> secret) ||
        ((fields >> robots) && (fields >> extra))) {
      return InvalidArgumentError(where +
                                  ": expected NAME ROLE SECRET [ROBOTS]");
    }
    std::vector<std::string> robot_names;
    std::istringstream robot_list(robots);
    for (std::string r; std::getline(robot_list, r, ',');) {
      Status valid = api::ValidateName(r, "robots");
      if (!valid.ok()) {
        return InvalidArgumentError(where + ": " + valid.message());
      }
      robot_names.push_back(r);
    }
    Status s = api::ValidateName(name, "name");
    if (!s.ok()) return InvalidArgumentError(where + ": " + s.message());
    StatusOr<Role> r = ParseRole(role);
    if (!r.ok())
      return InvalidArgumentError(where + ": " + r.status().message());
    if (secret.size() < 16) {
      return InvalidArgumentError(where +
                                  ": the secret must have at least 16 "
                                  "characters");
    }
    if (!names.insert(name).second) {
      return InvalidArgumentError(where + ": duplicate name '" + name + "'");
    }
    if (!secrets.insert(secret).second) {
      return InvalidArgumentError(where + ": secret used twice");
    }
    out.push_back({name, *r, secret, std::move(robot_names)});
  }
  return out;
}

StatusOr<std::unique_ptr<TokenRegistry>> TokenRegistry::Load(
    storage::KnowledgeStore* store) {
  std::unique_ptr<TokenRegistry> registry(new TokenRegistry(store));
  RETURN_IF_ERROR(registry->Reload());
  return registry;
}

Status TokenRegistry::Reload() const {
  // The generation first: a change committed between the two reads is then
  // loaded now and loaded again at the next check, never missed.
  StatusOr<int64_t> generation = store_->TokensGeneration();
  ASSIGN_OR_RETURN(std::vector<storage::TokenRecord> records,
                   store_->LoadTokens());
  std::map<std::string, Principal> by_hash;
  for (const storage::TokenRecord& t : records) {
    StatusOr<Role> role = ParseRole(t.role);
    if (!role.ok()) {
      return DataLossError("stored token '" + t.name +
                           "': " + role.status().message());
    }
    by_hash[t.token_sha256] = Principal{t.name, *role, t.robots};
  }
  {
    std::unique_lock<std::shared_mutex> lock(mu_);
    by_hash_ = std::move(by_hash);
    records_ = std::move(records);
  }
  counts_changes_ = generation.status().code() != StatusCode::kUnimplemented;
  generation_ =
      generation.ok() ? std::optional<int64_t>(*generation) : std::nullopt;
  last_check_.store(Clock::now().time_since_epoch().count());
  return OkStatus();
}

void TokenRegistry::CheckForChanges(Clock::duration age) const {
  const auto since = [this] {
    return Clock::now() -
           Clock::time_point(Clock::duration(last_check_.load()));
  };
  if (since() < age) return;
  std::unique_lock<std::mutex> change(change_mu_, std::try_to_lock);
  if (!change.owns_lock() || since() < age) return;
  last_check_.store(Clock::now().time_since_epoch().count());
  if (!counts_changes_) return;  // the store serves this process alone
  StatusOr<int64_t> generation = store_->TokensGeneration();
  if (!generation.ok() || generation_ == *generation) return;
  // A failed reload keeps the tokens last loaded; the next check tries again.
  (void)Reload();
}

StatusOr<Principal> TokenRegistry::Authenticate(std::string_view secret) const {
  const std::string hash = Sha256Hex(secret);
  const auto find = [&]() -> std::optional<Principal> {
    std::shared_lock<std::shared_mutex> lock(mu_);
    auto it = by_hash_.find(hash);
    if (it == by_hash_.end()) return std::nullopt;
    return it->second;
  };
  CheckForChanges(kTokenCheckInterval);
  std::optional<Principal> who = find();
  if (!who) {
    CheckForChanges(kUnknownTokenCheckInterval);
    who = find();
  }
  if (!who) return UnauthenticatedError("unknown token");
  return *std::move(who);
}

Status TokenRegistry::Put(const std::string& name, Role role,
                          const std::string& secret, const std::string& actor,
                          const std::vector<std::string>& robots) {
  KS_CHECK(IsValidName(name)) << "TokenRegistry::Put: name '" << name << "'";
  for (const std::string& r : robots) {
    KS_CHECK(IsValidName(r)) << "TokenRegistry::Put: robot '" << r << "'";
  }
  storage::TokenRecord record;
  record.name = name;
  record.role = std::string(RoleName(role));
  record.token_sha256 = Sha256Hex(secret);
  record.robots = robots;
  std::lock_guard<std::mutex> change(change_mu_);
  RETURN_IF_ERROR(store_->PutToken(record, actor));
  return Reload();
}

StatusOr<std::string> TokenRegistry::Issue(
    const std::string& name, Role role, const std::string& actor,
    const std::vector<std::string>& robots) {
  ASSIGN_OR_RETURN(std::string secret, GenerateTokenSecret());
  RETURN_IF_ERROR(Put(name, role, secret, actor, robots));
  return secret;
}

Status TokenRegistry::Remove(const std::string& name,
                             const std::string& actor) {
  std::lock_guard<std::mutex> change(change_mu_);
  RETURN_IF_ERROR(store_->DeleteToken(name, actor));
  return Reload();
}

StatusOr<TokenRegistry::FileResult> TokenRegistry::AddFromFile(
    const std::vector<TokenFileEntry>& entries, const std::string& actor) {
  FileResult result;
  for (const TokenFileEntry& e : entries) {
    const std::string hash = Sha256Hex(e.secret);
    bool stored = false;
    {
      std::shared_lock<std::shared_mutex> lock(mu_);
      for (const storage::TokenRecord& t : records_) {
        stored = stored || t.name == e.name || t.token_sha256 == hash;
      }
    }
    if (stored) {
      result.kept.push_back(e.name);
      continue;
    }
    const Status put = Put(e.name, e.role, e.secret, actor, e.robots);
    if (put.code() == StatusCode::kFailedPrecondition) {
      result.revoked.push_back(e.name);
    } else if (!put.ok()) {
      return put;
    } else {
      result.added.push_back(e.name);
    }
  }
  return result;
}

std::vector<TokenRegistry::Listed> TokenRegistry::List() const {
  CheckForChanges(kTokenCheckInterval);
  std::shared_lock<std::shared_mutex> lock(mu_);
  std::vector<Listed> out;
  for (const storage::TokenRecord& t : records_) {
    StatusOr<Role> role = ParseRole(t.role);
    out.push_back({t.name, role.ok() ? *role : Role::kReader, t.created_at,
                   t.created_by, t.robots});
  }
  return out;
}

size_t TokenRegistry::size() const {
  std::shared_lock<std::shared_mutex> lock(mu_);
  return records_.size();
}

}  // namespace engram::server
