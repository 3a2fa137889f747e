// Bearer tokens and roles: who may do what on the knowledge server.
//
// Every request but /healthz carries `Authorization: Bearer <secret>`. The
// secret is looked up by its SHA-256 (only hashes are stored, in the tokens
// table, so a copy of the database grants nothing); the token's name is the
// principal that the audit log records. Roles, from most to least trusted:
//   admin   everything, including deleting knowledge and managing tokens;
//   teacher teach, correct, teach affordances and grasps, import, export;
//   robot   ask and plan grasps; teach too when the server runs with
//           --robots-may-teach;
//   reader  ask and read only.
// SHA-256 comes from Nettle (Debian's libnettle, also GnuTLS's): a small,
// audited C library, where OpenSSL would bring far more than one hash.
// Secrets come from the kernel's CSPRNG (getrandom), not from engram's
// seeded Rng: they must be unpredictable, not reproducible.
//
// The database is the source of truth for tokens, also when several engramd
// serve one database (replicas on one SQLite file): each caches the tokens
// and reloads them when the store's tokens generation has moved, checked at
// most every kTokenCheckInterval on a request, or kUnknownTokenCheckInterval
// when the secret offered is unknown. A token revoked through one replica is
// refused by the others within kTokenCheckInterval (and one read of the
// database); a token created through one works on the others from
// kUnknownTokenCheckInterval after its creation.
//
// TokenRegistry is thread-safe: lookups take a shared lock, changes are
// serialised and take an exclusive one after the database has committed them.
#ifndef ENGRAM_SERVER_AUTH_H_
#define ENGRAM_SERVER_AUTH_H_

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <shared_mutex>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.h"
#include "storage/knowledge_store.h"

namespace engram::server {

/// How often a request makes TokenRegistry check the database for token
/// changes made by another process, at most.
inline constexpr std::chrono::milliseconds kTokenCheckInterval{1000};
/// The same when the secret offered is unknown (it may be new elsewhere).
inline constexpr std::chrono::milliseconds kUnknownTokenCheckInterval{100};

enum class Role { kReader = 0, kRobot = 1, kTeacher = 2, kAdmin = 3 };

std::string_view RoleName(Role role);
/// "admin", "teacher", "robot", "reader"; InvalidArgument otherwise.
StatusOr<Role> ParseRole(std::string_view name);

/// What a request wants to do.
enum class Permission { kAsk, kPlan, kTeach, kTransfer, kAdmin };

/// Whether `role` may do `permission`; robots teach only when
/// `robots_may_teach`.
bool Allows(Role role, Permission permission, bool robots_may_teach);

/// The authenticated caller of a request.
struct Principal {
  std::string name;
  Role role = Role::kReader;
  /// The robots the caller may act as; empty for any robot.
  std::vector<std::string> robots;
};

/// OK if `who` may act as `robot` (post its scenes, act on its tracked
/// objects by TrackID); PermissionDenied naming both otherwise. A token
/// that names no robots may act as any: any robot process could otherwise
/// post as another robot and overwrite its world model.
Status MayActAs(const Principal& who, const std::string& robot);

/// Lower-case hex SHA-256 of `bytes`.
std::string Sha256Hex(std::string_view bytes);

/// A new secret: "egt_" + 32 random bytes in hex. Internal error if the
/// kernel's random source fails.
StatusOr<std::string> GenerateTokenSecret();

/// One line of a tokens file.
struct TokenFileEntry {
  std::string name;
  Role role = Role::kReader;
  std::string secret;
  std::vector<std::string> robots;
};

/// Parses a tokens file: one token per line, `NAME ROLE SECRET [ROBOTS]`,
/// separated by blanks, ROBOTS the comma-separated robot names the token may
/// act as (any when absent); '#' starts a comment. InvalidArgument naming
/// the line for a bad name, role or robot name, a secret shorter than 16
/// characters, or a duplicate name or secret.
StatusOr<std::vector<TokenFileEntry>> ParseTokensFile(std::string_view text);

class TokenRegistry {
 public:
  /// Loads the stored tokens. @pre store outlives the registry.
  static StatusOr<std::unique_ptr<TokenRegistry>> Load(
      storage::KnowledgeStore* store);

  /// The principal of a bearer secret; Unauthenticated if unknown. First
  /// reloads the tokens if another process changed them (at most every
  /// kTokenCheckInterval, kUnknownTokenCheckInterval for an unknown secret);
  /// while the database cannot be read, the tokens last loaded stay.
  StatusOr<Principal> Authenticate(std::string_view secret) const;

  /// Stores (or replaces, by name) a token with the given secret, that may
  /// act as `robots` (any robot when empty). @pre `name` and the robots are
  /// valid names (common/names.h): the wire layer and the tokens file
  /// parser check them.
  Status Put(const std::string& name, Role role, const std::string& secret,
             const std::string& actor,
             const std::vector<std::string>& robots = {});
  /// Creates a token with a fresh secret and returns the secret (the only
  /// time it is ever shown). @pre as for Put.
  StatusOr<std::string> Issue(const std::string& name, Role role,
                              const std::string& actor,
                              const std::vector<std::string>& robots = {});
  /// Deletes the token; its secret is revoked for good (storage/). NotFound
  /// if there is no such token.
  Status Remove(const std::string& name, const std::string& actor);

  /// What AddFromFile did with each entry, by name.
  struct FileResult {
    /// The database had never seen the token: stored.
    std::vector<std::string> added;
    /// Already stored under that name or with that secret: the stored token
    /// stays as it is, whatever the file says.
    std::vector<std::string> kept;
    /// The secret was revoked (deleted or replaced through the API): not
    /// stored again.
    std::vector<std::string> revoked;
  };
  /// Applies a tokens file, read at every start: the database is the source
  /// of truth, so the file only adds tokens the database has never seen, and
  /// a token deleted through the API stays deleted. Rotating a secret is
  /// DELETE and POST /v1/tokens, not an edit of the file.
  StatusOr<FileResult> AddFromFile(const std::vector<TokenFileEntry>& entries,
                                   const std::string& actor);

  struct Listed {
    std::string name;
    Role role;
    std::string created_at;
    std::string created_by;
    std::vector<std::string> robots;
  };
  /// The tokens, checked for changes by another process as Authenticate.
  std::vector<Listed> List() const;
  size_t size() const;

 private:
  using Clock = std::chrono::steady_clock;

  explicit TokenRegistry(storage::KnowledgeStore* store) : store_(store) {}
  // Reads the generation, then the tokens, and installs them. @pre
  // change_mu_ is held (or the registry is not shared yet).
  Status Reload() const;
  // Reloads if the generation moved, when the last check is at least `age`
  // old and no other thread is checking or changing the tokens (a request
  // then uses the tokens it has rather than wait).
  void CheckForChanges(Clock::duration age) const;

  storage::KnowledgeStore* store_;
  // Held across a change and the reload after it, and across a check, so
  // that snapshots are installed in the order the changes committed (a
  // reload of an older snapshot would bring a deleted token back).
  mutable std::mutex change_mu_;
  // The store's tokens generation when the tokens were last loaded (unset
  // if it could not be read), and whether the store counts changes at all.
  // Guarded by change_mu_.
  mutable std::optional<int64_t> generation_;
  mutable bool counts_changes_ = false;
  // When the generation was last checked (Clock ticks).
  mutable std::atomic<Clock::rep> last_check_{0};
  mutable std::shared_mutex mu_;
  mutable std::map<std::string, Principal> by_hash_;
  mutable std::vector<storage::TokenRecord> records_;
};

}  // namespace engram::server

#endif  // ENGRAM_SERVER_AUTH_H_
