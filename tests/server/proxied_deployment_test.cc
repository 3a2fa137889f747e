// The deployment for untrusted networks: engramd behind haproxy, started by
// scripts/serve_proxied.sh with deploy/haproxy/engram.cfg, exactly as a user
// starts it. 200 clients, each from its own loopback address (so that no
// per-address cap helps), open a connection and send half a request head;
// while all of them are still open a robot asks for /healthz and a
// recognition, and must be answered. engramd alone answers that robot 503
// at once (its workers are held, its queue full): bounded, but not served.
#include <arpa/inet.h>
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "tests/server/engramd_testing.h"
#include "tests/testing/paths.h"
#include "tests/testing/status_matchers.h"

namespace engram::testing {
namespace {

using ::testing::StartsWith;

constexpr int kSlowClients = 200;

bool HaproxyInstalled() {
  return std::system("command -v haproxy >/dev/null 2>&1") == 0;
}

// A connection to 127.0.0.1:`port` from 127.0.0.`host`, which has sent half
// a request head; -1 if it could not connect.
int SlowConnection(int port, int host) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in from{};
  from.sin_family = AF_INET;
  from.sin_addr.s_addr = htonl(0x7f000000u | static_cast<uint32_t>(host));
  if (bind(fd, reinterpret_cast<sockaddr*>(&from), sizeof from) != 0) {
    close(fd);
    return -1;
  }
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<uint16_t>(port));
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&to), sizeof to) != 0) {
    close(fd);
    return -1;
  }
  if (!SendAll(
          fd, "POST /v1/recognize HTTP/1.1\r\nHost: localhost\r\nContent-Le")) {
    close(fd);
    return -1;
  }
  return fd;
}

// Whether the server still holds `fd` open (nothing to read, no end).
bool StillOpen(int fd) {
  char c;
  const ssize_t n = recv(fd, &c, 1, MSG_DONTWAIT | MSG_PEEK);
  return n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK);
}

// scripts/serve_proxied.sh as a child process in its own process group.
class ProxiedEngramd {
 public:
  ProxiedEngramd(const TempDir& dir, int public_port) : port_(public_port) {
    std::vector<std::string> args = {
        "/bin/bash",   SourceDir() + "/scripts/serve_proxied.sh",
        EngramdPath(), "127.0.0.1:" + std::to_string(port_),
        "--db",        dir.File("k.db"),
        "--tokens",    WriteTokensFile(dir),
        "--quiet"};
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const std::string log = dir.File("proxied.log");
    // The slow clients must stay open for the whole test: a long head
    // deadline, so that only the proxy's design can keep the robot served.
    setenv("ENGRAM_HEADER_TIMEOUT", "60s", 1);
    pid_ = fork();
    KS_CHECK(pid_ >= 0);
    if (pid_ == 0) {
      setpgid(0, 0);
      const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        dup2(fd, STDERR_FILENO);
        dup2(fd, STDOUT_FILENO);
      }
      execv(argv[0], argv.data());
      _exit(127);
    }
    unsetenv("ENGRAM_HEADER_TIMEOUT");
  }
  ~ProxiedEngramd() {
    kill(-pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
  }
  int port() const { return port_; }

 private:
  int port_;
  pid_t pid_ = -1;
};

bool AnswersHealthz(int port) {
  const auto until =
      std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < until) {
    client::Client c = ClientOn(port, kRobotToken, 1000);
    if (c.Health().ok()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

struct Held {
  std::vector<int> fds;
  ~Held() {
    for (int fd : fds) close(fd);
  }
};

void HoldSlowClients(int port, Held* held) {
  for (int i = 0; i < kSlowClients; ++i) {
    const int fd = SlowConnection(port, 2 + i);
    ASSERT_GE(fd, 0) << "slow client " << i << " could not connect";
    held->fds.push_back(fd);
  }
  // Let both servers take every connection in.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
}

TEST(ProxiedDeploymentTest,
     RobotIsServedWhileTwoHundredSlowClientsHoldConnections) {
  ASSERT_TRUE(HaproxyInstalled())
      << "haproxy is not installed (scripts/install_deps.sh installs it)";
  TempDir dir;
  ProxiedEngramd proxied(dir, FreePort());
  ASSERT_TRUE(AnswersHealthz(proxied.port()))
      << "scripts/serve_proxied.sh did not come up; see its log in "
      << dir.path();
  client::Client teacher = ClientOn(proxied.port(), kTeacherToken);
  api::TeachViewRequest teach;
  teach.cloud = ToWire(SyntheticView("box", 1, 800));
  ASSERT_OK(teacher.TeachView("box", teach));

  Held slow;
  HoldSlowClients(proxied.port(), &slow);
  if (HasFatalFailure()) return;
  client::Client robot = ClientOn(proxied.port(), kRobotToken, 5000);
  api::RecognizeRequest ask;
  ask.cloud = ToWire(SyntheticView("box", 2, 800));
  double slowest_ms = 0;
  for (int i = 0; i < 10; ++i) {
    const auto start = std::chrono::steady_clock::now();
    ASSERT_OK(robot.Health());
    StatusOr<api::RecognizeResponse> r = robot.Recognize(ask);
    ASSERT_OK(r);
    EXPECT_EQ(r->category, "box");
    slowest_ms =
        std::max(slowest_ms, std::chrono::duration<double, std::milli>(
                                 std::chrono::steady_clock::now() - start)
                                 .count());
  }
  int open = 0;
  for (int fd : slow.fds) open += StillOpen(fd) ? 1 : 0;
  EXPECT_EQ(open, kSlowClients) << "the slow clients were let go: the robot "
                                   "was not served while they held on";
  std::printf(
      "behind haproxy, %d slow clients open: slowest healthz + "
      "recognize pair %.1f ms\n",
      open, slowest_ms);
}

TEST(ProxiedDeploymentTest,
     EngramdAloneAnswersTheRobot503WhileSlowClientsHoldItsWorkers) {
  TempDir dir;
  auto server = EngramdProcess::Start(
      dir.File("k.db"), dir.path(),
      {"--tokens", WriteTokensFile(dir), "--header-timeout", "60"});
  ASSERT_OK(server);
  Held slow;
  HoldSlowClients((*server)->port(), &slow);
  if (HasFatalFailure()) return;
  const auto start = std::chrono::steady_clock::now();
  const std::string answer = RawExchange(
      (*server)->port(),
      "GET /healthz HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n");
  std::printf("engramd alone, %d slow clients open: answered in %.1f ms\n",
              kSlowClients,
              std::chrono::duration<double, std::milli>(
                  std::chrono::steady_clock::now() - start)
                  .count());
  EXPECT_THAT(answer, StartsWith("HTTP/1.1 503"));
}

}  // namespace
}  // namespace engram::testing
