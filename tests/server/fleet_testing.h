// What the fleet tests share: haproxy started
// from deploy/haproxy/fleet.cfg in front of engramd replicas
// (docs/fleet.md). Header-only, like engramd_testing.h.
#ifndef ENGRAM_TESTS_SERVER_FLEET_TESTING_H_
#define ENGRAM_TESTS_SERVER_FLEET_TESTING_H_

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "clients/cpp/engram_client.h"
#include "common/check.h"
#include "tests/server/engramd_testing.h"
#include "tests/testing/paths.h"

extern char** environ;

namespace engram::testing {

inline constexpr const char* kHaproxy = "/usr/sbin/haproxy";

// haproxy -db -f deploy/haproxy/fleet.cfg with the template's variables in
// its environment; killed and waited for by the destructor.
class HaproxyProcess {
 public:
  HaproxyProcess(const std::string& log_path, int public_port,
                 const std::vector<int>& replicas) {
    std::vector<std::string> env;
    for (char** e = environ; *e != nullptr; ++e) env.emplace_back(*e);
    env.push_back("ENGRAM_PUBLIC=127.0.0.1:" + std::to_string(public_port));
    for (size_t i = 0; i < replicas.size(); ++i) {
      env.push_back("ENGRAM_REPLICA" + std::to_string(i + 1) +
                    "=127.0.0.1:" + std::to_string(replicas[i]));
    }
    env.push_back("ENGRAM_ERRORS=" + SourceDir() + "/deploy/haproxy/errors");
    std::vector<std::string> args = {kHaproxy, "-db", "-f",
                                     SourceDir() + "/deploy/haproxy/fleet.cfg"};
    std::vector<char*> argv, envp;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    for (std::string& e : env) envp.push_back(e.data());
    envp.push_back(nullptr);
    log_path_ = log_path;
    pid_ = fork();
    KS_CHECK(pid_ >= 0);
    if (pid_ == 0) {
      const int fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        dup2(fd, STDERR_FILENO);
        dup2(fd, STDOUT_FILENO);
      }
      execve(argv[0], argv.data(), envp.data());
      _exit(127);
    }
  }
  ~HaproxyProcess() {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }
  bool running() const { return waitpid(pid_, nullptr, WNOHANG) == 0; }
  std::string Log() const {
    std::ifstream in(log_path_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

 private:
  pid_t pid_ = -1;
  std::string log_path_;
};

/// What `robot`'s replica answers, as it wrote it, to a fixed set of
/// questions: recognize views of four shapes (seeds first_seed to
/// first_seed + 2) and plan a grasp. Two replicas that agree give the same
/// strings.
inline std::vector<std::string> FixedAnswers(client::Client& robot,
                                             uint64_t first_seed = 101) {
  std::vector<std::string> out;
  for (const char* kind : {"box", "can", "cone", "plate"}) {
    for (uint64_t seed = first_seed; seed < first_seed + 3; ++seed) {
      api::RecognizeRequest ask;
      ask.cloud = ToWire(SyntheticView(kind, seed));
      StatusOr<api::RecognizeResponse> r = robot.Recognize(ask);
      out.push_back(r.ok() ? robot.last_exchange().response.body
                           : r.status().ToString());
    }
  }
  api::PlanGraspRequest plan;
  plan.cloud = ToWire(GraspObject(5));
  StatusOr<api::PlanGraspResponse> p = robot.PlanGrasp(plan);
  out.push_back(p.ok() ? robot.last_exchange().response.body
                       : p.status().ToString());
  return out;
}

}  // namespace engram::testing

#endif  // ENGRAM_TESTS_SERVER_FLEET_TESTING_H_
