// engramd against clients that hold its workers: slow heads and bodies,
// endless request lines, too many connections from one client, more
// connections than workers. Each test is named after what such a client
// did; each checks the answer engramd gives it (a status with an error
// body, before the connection is closed) and that engramd serves others.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/socket.h>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "tests/server/engramd_testing.h"
#include "tests/testing/status_matchers.h"

namespace engram::testing {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

// A client that sends `head`, then one byte of `trickle` every `every`
// until the server closes or `total` bytes went: on its own thread.
class Trickler {
 public:
  Trickler(int fd, std::string head, char trickle,
           std::chrono::milliseconds every, size_t total)
      : thread_([=] {
          if (!SendAll(fd, head)) return;
          for (size_t i = 0; i < total && !stop_; ++i) {
            std::this_thread::sleep_for(every);
            if (!SendAll(fd, std::string(1, trickle))) return;
          }
        }) {}
  ~Trickler() {
    stop_ = true;
    thread_.join();
  }

 private:
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// One request on a connection that stays open; returns the answer's first
// bytes (enough for the status line and headers of a small answer).
std::string AskKeepingOpen(int fd, const std::string& extra_headers = "") {
  KS_CHECK(SendAll(fd, "GET /healthz HTTP/1.1\r\nHost: localhost\r\n" +
                           extra_headers + "\r\n"));
  char buf[4096];
  const ssize_t n = read(fd, buf, sizeof buf);
  return n > 0 ? std::string(buf, static_cast<size_t>(n)) : "";
}

std::string Healthz(int port, const std::string& extra_headers = "") {
  return RawExchange(port,
                     "GET /healthz HTTP/1.1\r\nHost: localhost\r\n"
                     "Connection: close\r\n" +
                         extra_headers + "\r\n");
}

// `Healthz` until it answers 200, for at most 10 s (a closed connection is
// counted out by the server's thread after the client's close).
bool HealthzComesBack(int port) {
  const auto until =
      std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < until) {
    if (Healthz(port).rfind("HTTP/1.1 200", 0) == 0) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

StatusOr<std::unique_ptr<EngramdProcess>> StartNoAuth(
    const TempDir& dir, std::vector<std::string> flags) {
  flags.insert(flags.begin(), "--no-auth");
  return EngramdProcess::Start(dir.File("k.db"), dir.path(), flags);
}

// A client sent its head a byte at a time, each within the read timeout,
// and held a worker for as long as it liked.
TEST(SlowClientsTest, SlowHeadIsCutOffAtTheHeaderDeadline) {
  TempDir dir;
  auto server = StartNoAuth(dir, {"--header-timeout", "1"});
  ASSERT_OK(server);
  const int fd = ConnectLoopback((*server)->port());
  Trickler slow(fd, "GET /healthz HTTP/1.1\r\nHost: localhost\r\nX-Slow: ", 'a',
                std::chrono::milliseconds(200), 100);
  const std::string answer = ReadToClose(fd);
  EXPECT_THAT(answer, StartsWith("HTTP/1.1 408"));
  EXPECT_THAT(answer, HasSubstr("\"DEADLINE_EXCEEDED\""));
  EXPECT_THAT(answer, HasSubstr("head not received within 1000 ms"));
  EXPECT_TRUE(HealthzComesBack((*server)->port()));
}

// A client sent a request line without an end: engramd kept all of it in
// memory (64 MB of it cost 192 MB).
TEST(SlowClientsTest, EndlessRequestLineIsRefusedAtTheHeadLimit) {
  TempDir dir;
  auto server = StartNoAuth(dir, {});
  ASSERT_OK(server);
  const int fd = ConnectLoopback((*server)->port());
  std::thread flood([fd] {
    const std::string block(size_t{1} << 16, 'a');
    if (!SendAll(fd, "GET /")) return;
    for (int i = 0; i < 1024 && SendAll(fd, block); ++i) {
    }
  });
  const std::string answer = ReadToClose(fd);
  flood.join();
  EXPECT_THAT(answer, StartsWith("HTTP/1.1 431"));
  EXPECT_THAT(answer, HasSubstr("request: head larger than 65536 bytes"));
  EXPECT_TRUE(HealthzComesBack((*server)->port()));
}

// A client sent a body a byte at a time and held a worker for as long as it
// liked.
TEST(SlowClientsTest, SlowBodyIsCutOffAtTheRequestDeadline) {
  TempDir dir;
  auto server = StartNoAuth(dir, {"--request-timeout", "1"});
  ASSERT_OK(server);
  const int fd = ConnectLoopback((*server)->port());
  Trickler slow(fd,
                "POST /v1/recognize HTTP/1.1\r\nHost: localhost\r\n"
                "Content-Type: application/json\r\nContent-Length: 100000\r\n"
                "\r\n{",
                ' ', std::chrono::milliseconds(200), 100);
  const std::string answer = ReadToClose(fd);
  EXPECT_THAT(answer, StartsWith("HTTP/1.1 408"));
  EXPECT_THAT(answer, HasSubstr("request not received within 1000 ms"));
  EXPECT_TRUE(HealthzComesBack((*server)->port()));
}

// One client opened connection after connection and held every worker.
TEST(SlowClientsTest, ClientOverItsConnectionCapGets429) {
  TempDir dir;
  auto server = StartNoAuth(dir, {"--max-connections-per-client", "3"});
  ASSERT_OK(server);
  const int port = (*server)->port();
  std::vector<int> held;
  for (int i = 0; i < 3; ++i) {
    held.push_back(ConnectLoopback(port));
    ASSERT_THAT(AskKeepingOpen(held.back()), StartsWith("HTTP/1.1 200"));
  }
  const std::string refused = Healthz(port);
  EXPECT_THAT(refused, StartsWith("HTTP/1.1 429"));
  EXPECT_THAT(refused, HasSubstr("Retry-After: 1"));
  EXPECT_THAT(refused, HasSubstr("\"RESOURCE_EXHAUSTED\""));
  EXPECT_THAT(refused, HasSubstr("the most one client may hold"));
  close(held.back());
  held.pop_back();
  EXPECT_TRUE(HealthzComesBack(port));
  for (int fd : held) close(fd);
}

// More clients than workers, each holding one: the next robot waited
// until one of them let go, however long that took.
TEST(SlowClientsTest, FullServerAnswers503WithRetryAfter) {
  TempDir dir;
  auto server = StartNoAuth(dir, {"--threads", "2", "--max-waiting", "0"});
  ASSERT_OK(server);
  const int port = (*server)->port();
  // Two connections in the middle of a request: both workers are held. A
  // worker may still be closing an earlier connection (the start's health
  // check): until it is free, its connection is refused too, and tried again.
  std::vector<int> held;
  for (int i = 0; i < 2; ++i) {
    const auto until =
        std::chrono::steady_clock::now() + std::chrono::seconds(10);
    std::string answer;
    do {
      if (!held.empty() && answer.rfind("HTTP/1.1 503", 0) == 0) {
        close(held.back());
        held.pop_back();
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
      held.push_back(ConnectLoopback(port));
      answer = AskKeepingOpen(held.back());
    } while (answer.rfind("HTTP/1.1 503", 0) == 0 &&
             std::chrono::steady_clock::now() < until);
    ASSERT_THAT(answer, StartsWith("HTTP/1.1 200"));
    ASSERT_TRUE(SendAll(held.back(), "GET /healthz HTTP/1.1\r\nHost: local"));
  }
  const std::string refused = Healthz(port);
  EXPECT_THAT(refused, StartsWith("HTTP/1.1 503"));
  EXPECT_THAT(refused, HasSubstr("Retry-After: 1"));
  EXPECT_THAT(refused, HasSubstr("\"UNAVAILABLE\""));
  EXPECT_THAT(refused, HasSubstr("every worker is busy"));
  for (int fd : held) close(fd);
  EXPECT_TRUE(HealthzComesBack(port));
}

// Behind a proxy every client has the proxy's address: the cap counts the
// client the proxy forwarded, and only a trusted proxy is believed.
TEST(SlowClientsTest, ForwardedClientsAreCountedApartBehindATrustedProxy) {
  TempDir dir;
  auto server = StartNoAuth(dir, {"--trusted-proxy", "127.0.0.1",
                                  "--max-connections-per-client", "2"});
  ASSERT_OK(server);
  const int port = (*server)->port();
  const std::string one = "X-Forwarded-For: 10.0.0.1\r\n";
  std::vector<int> held;
  for (int i = 0; i < 2; ++i) {
    held.push_back(ConnectLoopback(port));
    ASSERT_THAT(AskKeepingOpen(held.back(), one), StartsWith("HTTP/1.1 200"));
  }
  const std::string refused = Healthz(port, one);
  EXPECT_THAT(refused, StartsWith("HTTP/1.1 429"));
  EXPECT_THAT(refused, HasSubstr("10.0.0.1 has 2 open"));
  EXPECT_THAT(Healthz(port, "X-Forwarded-For: 10.0.0.2\r\n"),
              StartsWith("HTTP/1.1 200"));
  for (int fd : held) close(fd);
}

}  // namespace
}  // namespace engram::testing
