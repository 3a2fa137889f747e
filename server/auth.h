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
// TokenRegistry is thread-safe: lookups take a shared lock, changes are
// serialised and take an exclusive one after the database has committed them.
#ifndef ENGRAM_SERVER_AUTH_H_
#define ENGRAM_SERVER_AUTH_H_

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

  /// The principal of a bearer secret; Unauthenticated if unknown.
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
  std::vector<Listed> List() const;
  size_t size() const;

 private:
  explicit TokenRegistry(storage::KnowledgeStore* store) : store_(store) {}
  Status Reload();

  storage::KnowledgeStore* store_;
  // Held across a change and the reload after it, so that snapshots are
  // installed in the order the changes committed (a reload of an older
  // snapshot would bring a deleted token back).
  std::mutex change_mu_;
  mutable std::shared_mutex mu_;
  std::map<std::string, Principal> by_hash_;
  std::vector<storage::TokenRecord> records_;
};

}  // namespace engram::server

#endif  // ENGRAM_SERVER_AUTH_H_
