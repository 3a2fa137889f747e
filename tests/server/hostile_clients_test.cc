// engramd against clients that are broken or hostile, over real sockets:
// each test is named after what such a client did, and checks that the
// server refused it, changed nothing and stayed up.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "api/base64.h"
#include "api/messages.h"
#include "tests/server/engramd_testing.h"
#include "tests/testing/hostile_pcd.h"
#include "tests/testing/status_matchers.h"

namespace engram::testing {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

std::string Request(const std::string& method, const std::string& path,
                    const std::string& host, const std::string& body = "") {
  std::string r = method + " " + path + " HTTP/1.1\r\nHost: " + host +
                  "\r\nConnection: close\r\n";
  if (!body.empty()) {
    r += "Content-Type: application/json\r\nContent-Length: " +
         std::to_string(body.size()) + "\r\n";
  }
  return r + "\r\n" + body;
}

// Without tokens a web page on the same machine could reach the admin API
// through a name of its own that resolves to 127.0.0.1 (DNS rebinding): its
// requests say that name in Host.
TEST(HostileClientsTest, NoAuthRefusesARequestAddressedToAnotherHost) {
  TempDir dir;
  auto server =
      EngramdProcess::Start(dir.File("k.db"), dir.path(), {"--no-auth"});
  ASSERT_OK(server);
  const int port = (*server)->port();
  const std::string p = std::to_string(port);
  for (const std::string& host : std::vector<std::string>{
           "localhost", "localhost:" + p, "127.0.0.1:" + p, "[::1]:" + p}) {
    EXPECT_THAT(RawExchange(port, Request("GET", "/v1/categories", host)),
                StartsWith("HTTP/1.1 200"))
        << host;
  }
  api::TeachViewRequest teach;
  teach.cloud = ToWire(SyntheticView("box", 1, 300));
  const std::string body =
      api::ToJson(teach, api::CloudEncoding::kXyz32).dump();
  for (const std::string& host : std::vector<std::string>{
           "attacker.example:" + p, "attacker.example", "127.0.0.1.nip.io"}) {
    const std::string answer = RawExchange(
        port, Request("POST", "/v1/categories/box/views", host, body));
    EXPECT_THAT(answer, StartsWith("HTTP/1.1 403")) << host;
    EXPECT_THAT(answer, HasSubstr("is not a loopback name")) << host;
  }
  // Nothing was taught, and the server still answers its own name.
  const std::string list =
      RawExchange(port, Request("GET", "/v1/categories", "localhost:" + p));
  EXPECT_THAT(list, StartsWith("HTTP/1.1 200"));
  EXPECT_THAT(list, Not(HasSubstr("\"box\"")));
}

// Under AddressSanitizer (the tested build) freed memory waits in a
// quarantine of 256 MB before it is reused, and the peak below would count
// it: engramd processes started after this call get a small one, so that
// the peak measures what the server keeps.
void SmallAsanQuarantineForChildren() {
  const char* options = std::getenv("ASAN_OPTIONS");
  std::string value = options == nullptr ? "" : options;
  value += (value.empty() ? "" : ":") + std::string("quarantine_size_mb=1");
  setenv("ASAN_OPTIONS", value.c_str(), 1);
}

// The value of `key` ("VmHWM:", "VmRSS:") in /proc/`pid`/status, in bytes.
size_t StatusBytes(pid_t pid, const std::string& wanted) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string key;
  while (status >> key) {
    if (key == wanted) {
      size_t kb = 0;
      status >> kb;
      return kb * 1024;
    }
  }
  return 0;
}

// The peak resident memory of process `pid` (VmHWM), in bytes.
size_t PeakMemory(pid_t pid) { return StatusBytes(pid, "VmHWM:"); }

// The CPU time process `pid` has used (all its threads), in seconds.
double CpuSeconds(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string field;
  double ticks = 0;
  // utime and stime are the 14th and 15th fields; the 2nd, the command in
  // parentheses, has no spaces for engramd.
  for (int i = 1; i <= 15 && stat >> field; ++i) {
    if (i >= 14) ticks += std::atof(field.c_str());
  }
  return ticks / static_cast<double>(sysconf(_SC_CLK_TCK));
}

// A gzip body of 256 MiB of zeros (about 256 KB on the wire) against a
// 1 MiB limit: engramd inflated all of it to drop everything past the
// limit, a quarter of a second of CPU for each such request (a few KB of
// gzip inflate to gigabytes). Reading stops at the limit now.
TEST(HostileClientsTest,
     GzipBodyBeyondTheLimitIsRefusedWithoutInflatingTheRest) {
  TempDir dir;
  auto server =
      EngramdProcess::Start(dir.File("k.db"), dir.path(),
                            {"--no-auth", "--max-body-bytes", "1048576"});
  ASSERT_OK(server);
  FILE* gzip = popen("head -c 268435456 /dev/zero | gzip -c", "r");
  ASSERT_NE(gzip, nullptr);
  std::string bomb;
  char buf[65536];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, gzip)) > 0) bomb.append(buf, n);
  ASSERT_EQ(pclose(gzip), 0);
  ASSERT_LT(bomb.size(), size_t{1} << 20);
  const double cpu_before = CpuSeconds((*server)->pid());
  const std::string answer = RawExchange(
      (*server)->port(),
      "POST /v1/recognize HTTP/1.1\r\nHost: localhost\r\nContent-Type: "
      "application/json\r\nContent-Encoding: gzip\r\nContent-Length: " +
          std::to_string(bomb.size()) + "\r\nConnection: close\r\n\r\n" + bomb);
  const double cpu = CpuSeconds((*server)->pid()) - cpu_before;
  EXPECT_THAT(answer, StartsWith("HTTP/1.1 413"));
  EXPECT_THAT(answer,
              HasSubstr("body: larger than the limit of 1048576 bytes"));
  std::printf("a %zu-byte gzip body of 256 MiB: %.3f s of engramd's CPU\n",
              bomb.size(), cpu);
  // Inflating 1 MiB takes about a millisecond, 256 MiB a quarter second.
  EXPECT_LT(cpu, 0.1) << "engramd inflated past the limit";
  EXPECT_OK(ClientOn((*server)->port(), "").Health());
}

// The resident memory of process `pid` now (VmRSS), in bytes.
size_t ResidentMemory(pid_t pid) { return StatusBytes(pid, "VmRSS:"); }

// Each GET /v1/export, served on whichever worker took its connection, left
// the memory it built the bundle in behind in that worker's malloc arena:
// 3,000 views (a 14 MB bundle), eight exports, 69 MB grew to 534 MB. A
// worker now gives memory back after an answer of 8 MB or more, and engramd
// keeps 4 arenas.
TEST(HostileClientsTest, RepeatedExportsDoNotPileUpInWorkerArenas) {
  TempDir dir;
  auto server = EngramdProcess::Start(
      dir.File("k.db"), dir.path(),
      {"--tokens", WriteTokensFile(dir), "--synchronous", "off"});
  ASSERT_OK(server);
  client::Client teacher = ClientOn((*server)->port(), kTeacherToken);
  for (int i = 0; i < 3000; ++i) {
    api::TeachViewRequest teach;
    teach.cloud = ToWire(SyntheticView("box", static_cast<uint64_t>(i), 300));
    ASSERT_OK(teacher.TeachView("c" + std::to_string(i % 20), teach));
  }
  std::vector<size_t> resident;
  for (int k = 0; k < 6; ++k) {
    // A new connection each time, so that other workers serve them.
    client::Client c = ClientOn((*server)->port(), kTeacherToken);
    ASSERT_OK(c.Export());
    // Answered on the same connection, so after whatever the worker does
    // once the export's answer is written.
    ASSERT_OK(c.Health());
    resident.push_back(ResidentMemory((*server)->pid()));
  }
  std::printf("resident after each export (MB):");
  for (size_t r : resident) std::printf(" %zu", r >> 20);
  std::printf("\n");
  // From the second export on, when the first one's buffers exist: in the
  // Release build 92 to 93 MB, where it was 181 to 406 MB (56 MB more each
  // time). Under AddressSanitizer its own allocator keeps what the first
  // export took and no more.
  EXPECT_LT(resident.back(), resident[1] + (size_t{32} << 20))
      << "the exports' memory stayed behind";
}

// 3 KB of binary_compressed PCD whose header declares 200 float fields for
// 500,000 points made engramd zero-fill 400 MB before it answered 400 (with
// 1,000 fields, 2 GB).
TEST(HostileClientsTest, SmallPcdDeclaringAHugeBodyAllocatesNothing) {
  SmallAsanQuarantineForChildren();
  TempDir dir;
  auto server = EngramdProcess::Start(dir.File("k.db"), dir.path(),
                                      {"--tokens", WriteTokensFile(dir)});
  ASSERT_OK(server);
  client::Client robot = ClientOn((*server)->port(), kRobotToken);
  ASSERT_OK(robot.Health());
  const size_t before = PeakMemory((*server)->pid());
  ASSERT_GT(before, 0u);
  for (const int fields : {200, 1000}) {
    const std::string pcd = CompressedPcdDeclaring(fields, 500'000, 800);
    const std::string body =
        "{\"cloud\": {\"encoding\": \"pcd\", \"data\": \"" +
        api::Base64Encode(pcd) + "\"}}";
    StatusOr<client::RawResponse> r = robot.Send("POST", "/v1/recognize", body);
    ASSERT_OK(r);
    EXPECT_GE(r->status, 400) << r->body;
    EXPECT_LT(r->status, 500) << r->body;
    EXPECT_THAT(r->body, HasSubstr("/cloud/data: PCD")) << fields;
  }
  const size_t growth = PeakMemory((*server)->pid()) - before;
  EXPECT_LT(growth, size_t{8} << 20) << "peak memory grew by " << growth;
  EXPECT_OK(robot.Health());
}

// Sends `head` (a request line and headers, without the blank line), then
// `total` bytes of JSON-looking body in chunks of 64 KiB, until done or the
// server stops reading; returns the answer's status line. The connection
// stays open for writing: httplib answers nothing to a half-closed one.
std::string SendChunked(int port, const std::string& head, size_t total) {
  const int fd = ConnectLoopback(port);
  auto send_all = [fd](const std::string& bytes) { return SendAll(fd, bytes); };
  bool open = send_all(head + "Transfer-Encoding: chunked\r\n\r\n");
  const std::string piece(64 << 10, '[');
  const std::string chunk = "10000\r\n" + piece + "\r\n";
  for (size_t sent = 0; open && sent < total; sent += piece.size()) {
    open = send_all(chunk);
  }
  if (open) send_all("0\r\n\r\n");
  const std::string answer = ReadToClose(fd);
  return answer.substr(0, answer.find("\r\n"));
}

// A chunked body of 300 MB to POST /v1/recognize was read whole, past the
// 32 MiB body limit (checked against Content-Length only), before the token
// was looked at: 1.3 GB of memory for one request. Here with a 1 MiB limit
// and 64 MB bodies, with a token, without one, and on a GET.
TEST(HostileClientsTest, ChunkedBodyBeyondTheLimitIsRefusedUnread) {
  SmallAsanQuarantineForChildren();
  TempDir dir;
  auto server = EngramdProcess::Start(
      dir.File("k.db"), dir.path(),
      {"--tokens", WriteTokensFile(dir), "--max-body-bytes", "1048576"});
  ASSERT_OK(server);
  const int port = (*server)->port();
  client::Client robot = ClientOn(port, kRobotToken);
  ASSERT_OK(robot.Health());
  const size_t before = PeakMemory((*server)->pid());
  const std::string post =
      "POST /v1/recognize HTTP/1.1\r\nHost: localhost\r\n"
      "Content-Type: application/json\r\n";
  const std::string bearer =
      std::string("Authorization: Bearer ") + kRobotToken + "\r\n";
  constexpr size_t k64MB = size_t{64} << 20;
  EXPECT_EQ(SendChunked(port, post + bearer, k64MB),
            "HTTP/1.1 413 Payload Too Large");
  EXPECT_EQ(SendChunked(port, post, k64MB), "HTTP/1.1 401 Unauthorized");
  EXPECT_EQ(
      SendChunked(port,
                  "GET /v1/categories HTTP/1.1\r\nHost: localhost\r\n" + bearer,
                  k64MB),
      "HTTP/1.1 400 Bad Request");
  const size_t growth = PeakMemory((*server)->pid()) - before;
  EXPECT_LT(growth, size_t{8} << 20) << "peak memory grew by " << growth;
  // A body within the limit still works, chunked or not.
  api::RecognizeRequest ask;
  ask.cloud = ToWire(SyntheticView("box", 3, 300));
  EXPECT_OK(robot.Recognize(ask));
  EXPECT_OK(robot.Health());
}

// The peak memory growth of a fresh engramd (a limit of 10,000 points) that
// answers `body` on `paths` with `status`; SIZE_MAX on failure.
size_t PeakGrowthAnswering(const std::string& body,
                           const std::vector<std::string>& paths, int status,
                           const std::string& message) {
  TempDir dir;
  auto server = EngramdProcess::Start(
      dir.File("k.db"), dir.path(),
      {"--tokens", WriteTokensFile(dir), "--max-points", "10000"});
  if (!server.ok()) return SIZE_MAX;
  client::Client robot = ClientOn((*server)->port(), kRobotToken);
  if (!robot.Health().ok()) return SIZE_MAX;
  const size_t before = PeakMemory((*server)->pid());
  for (const std::string& path : paths) {
    StatusOr<client::RawResponse> r = robot.Send("POST", path, body);
    if (!r.ok()) return SIZE_MAX;
    EXPECT_EQ(r->status, status) << path << ": " << r->body;
    EXPECT_THAT(r->body, HasSubstr(message)) << path;
  }
  // A cloud within the limit is still recognised.
  api::RecognizeRequest ask;
  ask.cloud = ToWire(SyntheticView("box", 3, 300));
  EXPECT_OK(robot.Recognize(ask));
  return PeakMemory((*server)->pid()) - before;
}

// A JSON body was parsed whole into a DOM before the cloud's point limit was
// checked: 32 MiB of "[0,0,0]," rows, within the body limit, raised
// engramd's peak memory by 1.7 GB before the answer 413. Here with a limit
// of 10,000 points, to POST /v1/recognize and as a robot's scene: the rows
// cost no more than a body of the same size that the parser refuses at its
// first byte, and a few MB more than the body itself.
TEST(HostileClientsTest,
     JsonBodyOfPointRowsBeyondTheLimitIsRefusedBeforeItsDomIsBuilt) {
  SmallAsanQuarantineForChildren();
  constexpr size_t kBodyLimit = size_t{32} << 20;
  const std::string head = "{\"cloud\": {\"points\": [";
  const std::string tail = "[0,0,0]]}}";
  const std::string row = "[0,0,0],";
  std::string rows = head;
  rows.reserve(kBodyLimit);
  while (rows.size() + row.size() + tail.size() <= kBodyLimit) rows += row;
  rows += tail;
  const std::vector<std::string> paths = {"/v1/recognize",
                                          "/v1/robots/r2/scenes"};
  const size_t junk = PeakGrowthAnswering(std::string(rows.size(), 'x'), paths,
                                          400, "body: invalid JSON at byte 1");
  const size_t growth = PeakGrowthAnswering(
      rows, paths, 413, "body: more than 74096 JSON values");
  ASSERT_NE(junk, SIZE_MAX);
  ASSERT_NE(growth, SIZE_MAX);
  std::printf(
      "a %zu-byte body: %zu MB of peak growth refused at its first "
      "byte, %zu MB as rows\n",
      rows.size(), junk >> 20, growth >> 20);
  EXPECT_LT(growth, junk + (size_t{16} << 20))
      << "peak memory grew by " << growth << ", " << junk
      << " for a body refused at its first byte";
  // And a few MB beyond the body itself: the body is read into one buffer
  // of its declared length (35 MB measured in the Release build).
  EXPECT_LT(growth, kBodyLimit + (size_t{16} << 20))
      << "peak memory grew by " << growth;
}

}  // namespace
}  // namespace engram::testing
