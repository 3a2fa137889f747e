// A private PostgreSQL server for one test (or suite): a cluster made by
// initdb in a temporary directory, served by `postgres` on a Unix socket in
// that directory only (listen_addresses=''), with trust authentication for
// the superuser "postgres". It can be stopped, fast or immediately (as a
// crash: the next start recovers from the WAL), and started again on the
// same socket, so that tests can take the server away under a store.
//
// The server runs with fsync=off: a commit still writes its WAL to the
// kernel before it returns (synchronous_commit), so what was acknowledged
// survives the server's processes dying, which is what the tests do to it;
// only the machine's crash would lose it. Without the fsyncs, crash
// recovery (which first syncs the whole data directory) and commits take
// milliseconds instead of seconds on a busy disk.
//
// The binaries are Debian's postgresql-15 (/usr/lib/postgresql/15/bin).
// When the test runs as root, initdb and postgres run as the unprivileged
// user "postgres" (which owns the directory), as runuser would start them:
// the child drops to that user itself between fork and exec, so that the
// server is the test's own child, signalled and waited for directly, and
// gets SIGQUIT (an immediate shutdown) if the test process dies. initdb runs
// once per build tree: its cluster is kept as a template
// (BUILD/tests/postgres_template) that each cluster copies.
//
// Thread-compatible.
#ifndef ENGRAM_TESTS_TESTING_POSTGRES_CLUSTER_H_
#define ENGRAM_TESTS_TESTING_POSTGRES_CLUSTER_H_

#include <sys/types.h>

#include <memory>
#include <string>

#include "common/status.h"
#include "tests/testing/temp_dir.h"

namespace engram::testing {

class PostgresCluster {
 public:
  enum class StopMode {
    /// SIGINT: sessions are ended, a checkpoint written.
    kFast,
    /// SIGQUIT: every process exits at once, as in a crash.
    kImmediate,
  };

  /// Makes a cluster in a new temporary directory and starts it (waiting
  /// until it accepts connections, at most 30 s). Unavailable with the
  /// server's log when it does not start.
  static StatusOr<std::unique_ptr<PostgresCluster>> Create();
  /// Stops the server (fast) and removes the directory.
  ~PostgresCluster();
  PostgresCluster(const PostgresCluster&) = delete;
  PostgresCluster& operator=(const PostgresCluster&) = delete;

  /// Starts the stopped server again, on the same socket and port.
  Status Start();
  /// Stops the server and waits for it to exit.
  Status Stop(StopMode mode = StopMode::kFast);
  bool running() const { return pid_ > 0; }

  /// Creates a database with a name unique to this cluster and returns its
  /// URI (Uri(name)).
  StatusOr<std::string> NewDatabase();
  /// postgresql://postgres@/DATABASE?host=SOCKET_DIR&port=PORT.
  std::string Uri(const std::string& database) const;
  /// Runs `sql` on the database of `uri` as the superuser (libpq).
  Status Execute(const std::string& uri, const std::string& sql) const;
  /// The first column of the first row of `sql`, as text.
  StatusOr<std::string> QueryText(const std::string& uri,
                                  const std::string& sql) const;

  const std::string& socket_dir() const { return dir_.path(); }
  int port() const { return port_; }
  /// What the server wrote (all its starts).
  std::string Log() const;

 private:
  PostgresCluster() : dir_("engram_pg") {}

  TempDir dir_;
  std::string data_dir_;
  std::string log_path_;
  int port_ = 0;
  pid_t pid_ = -1;
  int databases_ = 0;
};

/// A cluster shared by the tests of this process, made at the first call
/// and stopped when the tests end; tests that stop their server make their
/// own. KS_CHECKs that it starts.
PostgresCluster& SharedPostgresCluster();

}  // namespace engram::testing

#endif  // ENGRAM_TESTS_TESTING_POSTGRES_CLUSTER_H_
