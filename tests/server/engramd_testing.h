// Helpers for the tests that run the real engramd: a temporary directory, a
// child engramd process on an OS-chosen loopback port, a tokens file with
// one token per role, and seeded synthetic object views on the wire.
#ifndef ENGRAM_TESTS_SERVER_ENGRAMD_TESTING_H_
#define ENGRAM_TESTS_SERVER_ENGRAMD_TESTING_H_

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "api/cloud.h"
#include "clients/cpp/engram_client.h"
#include "common/check.h"
#include "common/random.h"
#include "common/status.h"
#include "perception/point_cloud.h"
#include "perception/pose.h"
#include "tests/testing/gripper_pose.h"
#include "tests/testing/paths.h"
#include "tests/testing/temp_dir.h"
#include "tools/synthetic_shapes.h"

namespace engram::testing {

inline constexpr const char* kAdminToken = "admin-secret-0123456789";
inline constexpr const char* kTeacherToken = "teacher-secret-0123456789";
inline constexpr const char* kRobotToken = "robot-secret-0123456789";
inline constexpr const char* kReaderToken = "reader-secret-0123456789";

/// Writes a tokens file with one token of each role; returns its path.
inline std::string WriteTokensFile(const TempDir& dir) {
  const std::string path = dir.File("tokens.txt");
  std::ofstream out(path);
  out << "# name role secret\n"
      << "ada admin " << kAdminToken << "\n"
      << "tom teacher " << kTeacherToken << "\n"
      << "r2 robot " << kRobotToken << "\n"
      << "viewer reader " << kReaderToken << "\n";
  return path;
}

inline std::string EngramdPath() {
  return ::engram::testing::BinaryDir() + "/server/engramd";
}

/// A child engramd on 127.0.0.1 with an OS-chosen port. The destructor
/// kills it if it still runs.
class EngramdProcess {
 public:
  /// Starts `engramd --db DB --listen 127.0.0.1:0 --port-file ... --quiet
  /// EXTRA...` with stderr to `log_path`, and waits (up to 20 s) for the
  /// port file.
  static StatusOr<std::unique_ptr<EngramdProcess>> Start(
      const std::string& db, const std::string& dir,
      const std::vector<std::string>& extra = {}) {
    static int counter = 0;
    const std::string port_file = dir + "/port." + std::to_string(getpid()) +
                                  "." + std::to_string(++counter);
    std::unique_ptr<EngramdProcess> p(new EngramdProcess());
    p->log_path_ = port_file + ".log";
    std::vector<std::string> args = {
        EngramdPath(), "--db",        db,       "--listen",
        "127.0.0.1:0", "--port-file", port_file};
    // ENGRAM_TEST_ACCESS_LOG=1 keeps the per-request log lines (debugging).
    const char* access_log = std::getenv("ENGRAM_TEST_ACCESS_LOG");
    if (access_log == nullptr || std::string(access_log) != "1") {
      args.push_back("--quiet");
    }
    args.insert(args.end(), extra.begin(), extra.end());
    // Everything the child needs is allocated before fork: only
    // async-signal-safe calls happen between fork and exec.
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const std::string log_path = p->log_path_;
    const pid_t pid = fork();
    if (pid < 0) return InternalError("fork failed");
    if (pid == 0) {
      const int fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        dup2(fd, STDERR_FILENO);
        dup2(fd, STDOUT_FILENO);
      }
      execv(argv[0], argv.data());
      _exit(127);
    }
    p->pid_ = pid;
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (std::chrono::steady_clock::now() < deadline) {
      std::ifstream in(port_file);
      int port = 0;
      if (in >> port && port > 0) {
        p->port_ = port;
        return p;
      }
      int status = 0;
      if (waitpid(pid, &status, WNOHANG) == pid) {
        p->pid_ = -1;
        return UnavailableError("engramd exited early (status " +
                                std::to_string(status) + "): " + p->Log());
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return DeadlineExceededError("engramd did not start: " + p->Log());
  }

  ~EngramdProcess() {
    if (pid_ > 0) Kill();
    if (std::getenv("ENGRAM_TEST_ACCESS_LOG") != nullptr) {
      std::fprintf(stderr, "%s", Log().c_str());
    }
  }

  int port() const { return port_; }
  pid_t pid() const { return pid_; }

  /// SIGTERM and wait; returns the exit code (or 128 + signal).
  int Terminate() { return SignalAndWait(SIGTERM); }
  /// SIGKILL and wait.
  void Kill() { SignalAndWait(SIGKILL); }

  std::string Log() const {
    std::ifstream in(log_path_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

 private:
  EngramdProcess() = default;
  int SignalAndWait(int sig) {
    if (pid_ <= 0) return -1;
    kill(pid_, sig);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    if (WIFEXITED(status)) return WEXITSTATUS(status);
    return 128 + WTERMSIG(status);
  }

  pid_t pid_ = -1;
  int port_ = 0;
  std::string log_path_;
};

inline api::WireCloud ToWire(const perception::PointCloud& cloud,
                             const std::string& frame = "camera") {
  api::WireCloud w;
  w.frame = frame;
  for (const auto& p : cloud.points) w.points.push_back({p.x(), p.y(), p.z()});
  return w;
}

/// A partial view of one of three object kinds ("box", "can", "mug"), seen
/// from a seeded viewpoint, turned about the vertical and moved on the table.
inline perception::PointCloud SyntheticView(const std::string& kind,
                                            uint64_t seed, int points = 1200) {
  Rng rng(seed);
  perception::PointCloud full;
  if (kind == "box") {
    full = synthetic::SampleBox(Eigen::Vector3d(0.16, 0.06, 0.22), points * 2,
                                rng);
  } else if (kind == "can") {
    full = synthetic::SampleCylinder(0.033, 0.12, points * 2, rng);
  } else {
    full = synthetic::SampleMug(0.045, 0.1, points * 2, rng);
  }
  const double azimuth = rng.Uniform(0, 6.283185307179586);
  const Eigen::Vector3d eye(0.6 * std::cos(azimuth), 0.6 * std::sin(azimuth),
                            0.45);
  perception::PointCloud view = synthetic::FacingPoints(full, eye);
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(rng.Uniform(-0.3, 0.3), Eigen::Vector3d::UnitZ())
          .toRotationMatrix();
  return synthetic::Transformed(
      view, R,
      Eigen::Vector3d(rng.Uniform(-0.2, 0.2), rng.Uniform(0.3, 0.6), 0));
}

/// The asymmetric grasp object of the grasp-memory tests, and a side grasp
/// on its +x face approaching along -x (X_WG, in the cloud's frame). Seed 21
/// is the sample on which the key point lands on the +x face (on some
/// samples the model picks the tower's back face: reported to models/).
inline perception::PointCloud GraspObject(uint64_t seed = 21,
                                          int points = 5000) {
  Rng rng(seed);
  return synthetic::SampleAsymmetric(points, rng);
}

inline perception::Pose SideGrasp() {
  return Gripper(Eigen::Vector3d(0.12, -0.01, 0.065), -Eigen::Vector3d::UnitX(),
                 Eigen::Vector3d::UnitZ());
}

/// A socket connected to 127.0.0.1:`port`, whose reads wait at most 30 s.
// A free TCP port on 127.0.0.1 (bound, read, released).
inline int FreePort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  KS_CHECK(bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0);
  socklen_t len = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  close(fd);
  return ntohs(a.sin_port);
}

inline int ConnectLoopback(int port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  KS_CHECK(fd >= 0);
  timeval timeout{30, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  KS_CHECK(connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0);
  return fd;
}

/// Sends all of `bytes` on `fd` (without SIGPIPE); false once the other end
/// closed.
inline bool SendAll(int fd, const std::string& bytes) {
  size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n =
        send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) return false;
    sent += static_cast<size_t>(n);
  }
  return true;
}

/// Everything the server sends on `fd` until it closes the connection;
/// closes `fd`.
inline std::string ReadToClose(int fd) {
  std::string answer;
  char buf[4096];
  ssize_t n;
  while ((n = read(fd, buf, sizeof buf)) > 0) {
    answer.append(buf, static_cast<size_t>(n));
  }
  close(fd);
  return answer;
}

/// Sends `request`, the bytes of a whole HTTP request, to 127.0.0.1:`port`
/// over a plain socket and returns all the server answers until it closes
/// the connection (so the request should say "Connection: close"). For what
/// the C++ client cannot send: another Host, odd headers, broken framing.
inline std::string RawExchange(int port, const std::string& request) {
  const int fd = ConnectLoopback(port);
  KS_CHECK(write(fd, request.data(), request.size()) ==
           static_cast<ssize_t>(request.size()));
  return ReadToClose(fd);
}

/// The C++ client of the engramd on 127.0.0.1:`port`, sending `token`.
inline client::Client ClientOn(
    int port, const std::string& token,
    int timeout_ms = client::ClientOptions{}.timeout_ms) {
  client::ClientOptions o;
  o.port = port;
  o.token = token;
  o.timeout_ms = timeout_ms;
  return client::Client(o);
}

/// Teaches the affordance "side_grasp" on GraspObject() and then the grasp
/// SideGrasp() for it, through `teacher`; returns the grasp's answer.
inline StatusOr<api::TeachGraspResponse> TeachSideGrasp(
    client::Client& teacher) {
  api::TeachAffordanceRequest aff;
  aff.cloud = ToWire(GraspObject());
  RETURN_IF_ERROR(teacher.TeachAffordance("side_grasp", aff).status());
  api::TeachGraspRequest grasp;
  grasp.cloud = ToWire(GraspObject());
  grasp.affordance = "side_grasp";
  const perception::Pose X_WG = SideGrasp();
  grasp.pose.position = {X_WG.position.x(), X_WG.position.y(),
                         X_WG.position.z()};
  grasp.pose.orientation = perception::QuaternionXyzw(X_WG.orientation);
  return teacher.TeachGrasp(grasp);
}

}  // namespace engram::testing

#endif  // ENGRAM_TESTS_SERVER_ENGRAMD_TESTING_H_
