#include "tests/testing/postgres_cluster.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <grp.h>
#include <gtest/gtest.h>
#include <libpq-fe.h>
#include <netinet/in.h>
#include <pwd.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

#include "common/check.h"
#include "tests/testing/paths.h"

namespace engram::testing {
namespace {

namespace fs = std::filesystem;

constexpr const char* kBin = "/usr/lib/postgresql/15/bin";

// Who the server's programs run as: the "postgres" user when the test is
// root (initdb and postgres refuse to run as root), else the test's user.
struct ServerUser {
  bool drop = false;
  uid_t uid = 0;
  gid_t gid = 0;
};

ServerUser TheServerUser() {
  ServerUser user;
  if (geteuid() != 0) return user;
  const passwd* pw = getpwnam("postgres");
  KS_CHECK(pw != nullptr) << "running as root, but there is no user "
                             "'postgres' (scripts/install_deps.sh installs "
                             "postgresql-15)";
  user.drop = true;
  user.uid = pw->pw_uid;
  user.gid = pw->pw_gid;
  return user;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Starts `args` with stdout and stderr appended to `log`, as `user` when it
// drops root; with `tied`, the child gets SIGQUIT when this process dies.
StatusOr<pid_t> Spawn(std::vector<std::string> args, const std::string& log,
                      const ServerUser& user, bool tied) {
  // Everything the child needs is made before fork: between fork and exec
  // only async-signal-safe calls happen.
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) return InternalError("fork failed");
  if (pid == 0) {
    const int out = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    const int in = open("/dev/null", O_RDONLY);
    if (out < 0 || in < 0) _exit(125);
    dup2(in, STDIN_FILENO);
    dup2(out, STDOUT_FILENO);
    dup2(out, STDERR_FILENO);
    if (user.drop && (setgroups(0, nullptr) != 0 || setgid(user.gid) != 0 ||
                      setuid(user.uid) != 0)) {
      _exit(126);
    }
    // After the change of user, which clears it.
    if (tied) prctl(PR_SET_PDEATHSIG, SIGQUIT);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

// Runs `args` to its end; Internal with `log` unless it exits 0.
Status Run(std::vector<std::string> args, const std::string& log,
           const ServerUser& user) {
  const std::string what = args[0];
  ASSIGN_OR_RETURN(const pid_t pid, Spawn(std::move(args), log, user, true));
  int status = 0;
  if (waitpid(pid, &status, 0) != pid || !WIFEXITED(status) ||
      WEXITSTATUS(status) != 0) {
    return InternalError(what + " failed (status " + std::to_string(status) +
                         "): " + ReadFile(log));
  }
  return OkStatus();
}

// The cluster initdb makes, kept in the build tree and copied for each
// cluster: made in a temporary directory the server's user owns, copied
// in, and renamed into place so that a concurrent test sees all of it or
// none (the loser of a race drops its copy).
StatusOr<std::string> Template(const ServerUser& user) {
  const std::string path = BinaryDir() + "/tests/postgres_template";
  if (fs::exists(path + "/PG_VERSION")) return path;
  TempDir work("engram_pg_initdb");
  if (user.drop && chown(work.path().c_str(), user.uid, user.gid) != 0) {
    return InternalError("cannot chown " + work.path());
  }
  const std::string log = work.File("initdb.log");
  RETURN_IF_ERROR(Run(
      {std::string(kBin) + "/initdb", "-D", work.File("data"), "-U", "postgres",
       "--auth=trust", "-E", "UTF8", "--locale=C", "--no-instructions"},
      log, user));
  std::error_code ec;
  fs::create_directories(fs::path(path).parent_path(), ec);
  const std::string staging = path + ".tmp." + std::to_string(getpid());
  RETURN_IF_ERROR(
      Run({"/bin/cp", "-a", work.File("data"), staging}, log, ServerUser()));
  if (std::rename(staging.c_str(), path.c_str()) != 0) {
    fs::remove_all(staging, ec);
    if (!fs::exists(path + "/PG_VERSION")) {
      return InternalError("cannot make the template cluster " + path);
    }
  }
  return path;
}

// A port no one listens on at the moment (it only names the socket file,
// whose directory is the cluster's own).
int FreePort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  KS_CHECK(fd >= 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof addr;
  KS_CHECK(bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0);
  KS_CHECK(getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0);
  close(fd);
  return ntohs(addr.sin_port);
}

// Connects to `uri`; the connection, or the error with libpq's message.
StatusOr<std::unique_ptr<PGconn, void (*)(PGconn*)>> Connect(
    const std::string& uri) {
  std::unique_ptr<PGconn, void (*)(PGconn*)> conn(PQconnectdb(uri.c_str()),
                                                  PQfinish);
  if (PQstatus(conn.get()) != CONNECTION_OK) {
    return UnavailableError("connect " + uri + ": " +
                            PQerrorMessage(conn.get()));
  }
  return conn;
}

}  // namespace

StatusOr<std::unique_ptr<PostgresCluster>> PostgresCluster::Create() {
  const ServerUser user = TheServerUser();
  std::unique_ptr<PostgresCluster> c(new PostgresCluster());
  if (user.drop && chown(c->dir_.path().c_str(), user.uid, user.gid) != 0) {
    return InternalError("cannot chown " + c->dir_.path());
  }
  c->data_dir_ = c->dir_.File("data");
  c->log_path_ = c->dir_.File("postgres.log");
  ASSIGN_OR_RETURN(const std::string tmpl, Template(user));
  RETURN_IF_ERROR(
      Run({"/bin/cp", "-a", tmpl, c->data_dir_}, c->log_path_, ServerUser()));
  c->port_ = FreePort();
  RETURN_IF_ERROR(c->Start());
  return c;
}

PostgresCluster::~PostgresCluster() {
  if (running()) (void)Stop(StopMode::kFast);
}

Status PostgresCluster::Start() {
  if (running()) return OkStatus();
  ASSIGN_OR_RETURN(
      pid_, Spawn({std::string(kBin) + "/postgres", "-D", data_dir_, "-k",
                   dir_.path(), "-p", std::to_string(port_), "-c",
                   "listen_addresses=", "-c", "shared_buffers=16MB", "-c",
                   "max_connections=40", "-c", "fsync=off"},
                  log_path_, TheServerUser(), true));
  const std::string ping = "host=" + dir_.path() +
                           " port=" + std::to_string(port_) +
                           " dbname=postgres user=postgres connect_timeout=2";
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < deadline) {
    if (PQping(ping.c_str()) == PQPING_OK) return OkStatus();
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return UnavailableError("postgres exited at start (status " +
                              std::to_string(status) + "): " + Log());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  (void)Stop(StopMode::kImmediate);
  return UnavailableError("postgres did not accept connections in 30 s: " +
                          Log());
}

Status PostgresCluster::Stop(StopMode mode) {
  if (!running()) return OkStatus();
  kill(pid_, mode == StopMode::kFast ? SIGINT : SIGQUIT);
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::seconds(60);
  int status = 0;
  while (waitpid(pid_, &status, WNOHANG) != pid_) {
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid_, SIGKILL);
      waitpid(pid_, &status, 0);
      pid_ = -1;
      return InternalError("postgres did not stop in 60 s: " + Log());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  pid_ = -1;
  return OkStatus();
}

StatusOr<std::string> PostgresCluster::NewDatabase() {
  const std::string name = "engram_" + std::to_string(++databases_);
  // A name made here, not a value: CREATE DATABASE takes no parameter.
  // FILE_COPY: a tenth of a second less than WAL_LOG per database.
  RETURN_IF_ERROR(Execute(Uri("postgres"),
                          "CREATE DATABASE " + name + " STRATEGY = FILE_COPY"));
  return Uri(name);
}

std::string PostgresCluster::Uri(const std::string& database) const {
  return "postgresql://postgres@/" + database + "?host=" + dir_.path() +
         "&port=" + std::to_string(port_);
}

Status PostgresCluster::Execute(const std::string& uri,
                                const std::string& sql) const {
  ASSIGN_OR_RETURN(auto conn, Connect(uri));
  std::unique_ptr<PGresult, void (*)(PGresult*)> r(
      PQexec(conn.get(), sql.c_str()), PQclear);
  const ExecStatusType status = PQresultStatus(r.get());
  if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK) {
    return InternalError(sql + ": " + PQerrorMessage(conn.get()));
  }
  return OkStatus();
}

StatusOr<std::string> PostgresCluster::QueryText(const std::string& uri,
                                                 const std::string& sql) const {
  ASSIGN_OR_RETURN(auto conn, Connect(uri));
  std::unique_ptr<PGresult, void (*)(PGresult*)> r(
      PQexec(conn.get(), sql.c_str()), PQclear);
  if (PQresultStatus(r.get()) != PGRES_TUPLES_OK) {
    return InternalError(sql + ": " + PQerrorMessage(conn.get()));
  }
  if (PQntuples(r.get()) < 1) return NotFoundError(sql + ": no row");
  return std::string(PQgetvalue(r.get(), 0, 0));
}

std::string PostgresCluster::Log() const { return ReadFile(log_path_); }

namespace {

std::unique_ptr<PostgresCluster>& SharedSlot() {
  static auto* slot = new std::unique_ptr<PostgresCluster>();
  return *slot;
}

// Stops the shared cluster when the tests end.
class SharedClusterEnvironment : public ::testing::Environment {
 public:
  void TearDown() override { SharedSlot().reset(); }
};

[[maybe_unused]] ::testing::Environment* const kSharedClusterEnvironment =
    ::testing::AddGlobalTestEnvironment(new SharedClusterEnvironment);

}  // namespace

PostgresCluster& SharedPostgresCluster() {
  std::unique_ptr<PostgresCluster>& slot = SharedSlot();
  if (slot == nullptr) {
    StatusOr<std::unique_ptr<PostgresCluster>> made = PostgresCluster::Create();
    KS_CHECK(made.ok()) << made.status().ToString();
    slot = *std::move(made);
  }
  return *slot;
}

}  // namespace engram::testing
