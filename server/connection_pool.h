// The threads that serve engramd's connections, and the count of open
// connections per client.
//
// cpp-httplib hands each accepted connection to a task queue and serves it
// on one thread for its whole keep-alive life. Its own pool queues without
// bound: once every worker holds a connection (slow clients, or robots
// that keep theirs open), every new connection waits, and a robot's
// request with it, for as long as the slowest client takes. This pool
// bounds that wait. A connection waits for a worker only while fewer than
// `max_waiting` others wait and for at most `max_wait`; past either it is
// handed to one of a few refusing threads, which answer 503 with
// Retry-After at once (server/guarded_http.h), so a well-behaved client
// learns in milliseconds that it should retry instead of hanging.
//
// Thread-safe.
#ifndef ENGRAM_SERVER_CONNECTION_POOL_H_
#define ENGRAM_SERVER_CONNECTION_POOL_H_

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace engram::server {

struct PoolOptions {
  /// Threads that serve connections (engramd --threads).
  int workers = 64;
  /// Connections that may wait for a worker at once; one more is refused.
  int max_waiting = 64;
  /// A connection that waited this long for a worker is refused.
  std::chrono::milliseconds max_wait{2000};
  /// Threads that answer refused connections.
  int refusers = 2;
};

/// What one connection and one client may take of engramd
/// (server/guarded_http.h applies them).
struct ConnectionLimits {
  /// From a request's first byte to the end of its head.
  std::chrono::milliseconds header_timeout{10'000};
  /// From a request's first byte to the end of its body; its answer has as
  /// long again to be written.
  std::chrono::milliseconds request_timeout{60'000};
  size_t max_header_bytes = size_t{64} << 10;
  int max_connections_per_client = 32;
  /// Peers whose X-Forwarded-For names the client (a proxy in front).
  std::vector<std::string> trusted_proxies;
  std::chrono::milliseconds keep_alive_idle{2'000};
  size_t keep_alive_max = 10'000;
  PoolOptions pool;
};

class ConnectionPool {
 public:
  explicit ConnectionPool(PoolOptions options);
  /// Shutdown().
  ~ConnectionPool();
  ConnectionPool(const ConnectionPool&) = delete;
  ConnectionPool& operator=(const ConnectionPool&) = delete;

  /// Runs `connection` on a worker, or on a refusing thread when the pool
  /// is full (then Refusing() is true while it runs). Every enqueued
  /// connection runs exactly once, also during Shutdown, so that its socket
  /// is closed.
  void Enqueue(std::function<void()> connection);

  /// Runs what is queued, then joins every thread. Idempotent.
  void Shutdown();

  /// How long the connection first in line has waited for a worker (zero
  /// when none waits): an idle keep-alive connection gives its worker up
  /// when this grows.
  std::chrono::milliseconds LongestWait() const;

  /// On the thread running a connection: whether it runs to be refused.
  static bool Refusing();

 private:
  using Clock = std::chrono::steady_clock;
  struct Waiting {
    std::function<void()> connection;
    Clock::time_point since;
  };
  void WorkerLoop();
  void RefuserLoop();

  const PoolOptions options_;
  mutable std::mutex mu_;
  std::condition_variable work_ready_;
  std::condition_variable refusal_ready_;
  std::deque<Waiting> waiting_;                  // guarded by mu_
  std::deque<std::function<void()>> to_refuse_;  // guarded by mu_
  size_t idle_ = 0;                              // guarded by mu_
  bool shutting_down_ = false;                   // guarded by mu_
  // waiting_.front().since, read unlocked; kNoneWaiting when none waits.
  static constexpr Clock::rep kNoneWaiting = 0;
  std::atomic<Clock::rep> first_waiting_since_{kNoneWaiting};
  void NoteFirstWaiting();  // @pre mu_ held
  std::vector<std::thread> threads_;
};

/// Open connections per client key (an address, or the address a trusted
/// proxy forwarded). Thread-safe.
class ClientCounter {
 public:
  explicit ClientCounter(int max_per_client) : max_(max_per_client) {}

  /// Counts one more connection of `client`; false (and nothing counted)
  /// when it already has the maximum.
  bool Enter(const std::string& client);
  /// @pre a matching Enter returned true.
  void Leave(const std::string& client);

 private:
  const int max_;
  std::mutex mu_;
  std::map<std::string, int> open_;  // guarded by mu_
};

}  // namespace engram::server

#endif  // ENGRAM_SERVER_CONNECTION_POOL_H_
