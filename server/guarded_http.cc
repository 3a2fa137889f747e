#include "server/guarded_http.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <malloc.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include "api/errors.h"

// cpp-httplib last: its macros clash with Eigen (docs/design.md).
#include <httplib.h>

namespace engram::server {

class Lingerer;

class GuardedServer : public httplib::Server {
 public:
  GuardedServer(ConnectionLimits options, RefusalObserver on_refused);
  ~GuardedServer() override;

  /// To be called by the pre-routing handler once a request's head is
  /// read: starts the body's deadline, and behind a trusted proxy counts
  /// the forwarded client. Returns false when the request is refused; `res`
  /// then holds the answer.
  bool OnHeaders(const httplib::Request& req, httplib::Response& res);

  /// Lets the kernel queue up to `backlog` connections not yet accepted
  /// (httplib listens with a backlog of 5: a burst of connections beyond it
  /// waits for SYN retries, seconds). @pre bound.
  void SetBacklog(int backlog);

  /// Closes the connection after the answer of the request being handled
  /// on this thread.
  static void CloseAfterThisRequest();

 private:
  bool process_and_close_socket(socket_t sock) override;
  void Refuse(socket_t sock, int http_status, const Status& error,
              const std::string& client);
  bool IsTrustedProxy(const std::string& peer) const;

  const ConnectionLimits options_;
  const RefusalObserver on_refused_;
  ConnectionPool* pool_ = nullptr;  // owned by httplib once made
  ClientCounter clients_;
  std::unique_ptr<Lingerer> lingerer_;
};

namespace {

using Clock = std::chrono::steady_clock;

// How often a waiting connection looks whether the server stops or other
// connections wait for its worker.
constexpr std::chrono::milliseconds kIdleSlice{50};
// How long a refused connection's input is drained before it is closed.
constexpr std::chrono::milliseconds kLinger{500};
constexpr size_t kMaxLingerBytes = size_t{256} << 10;
// How long a connection must wait for a worker, and a keep-alive
// connection must be idle, before the latter gives its worker up.
constexpr std::chrono::milliseconds kGiveUpAfter{100};
// An answer at least this large gives the memory it took back to the system.
constexpr size_t kTrimAfterBytes = size_t{8} << 20;

const char* ReasonPhrase(int status) {
  switch (status) {
    case 408:
      return "Request Timeout";
    case 429:
      return "Too Many Requests";
    case 431:
      return "Request Header Fields Too Large";
    case 503:
      return "Service Unavailable";
    default:
      return "Error";
  }
}

std::string CannedAnswer(int status, const Status& error) {
  const std::string body = api::ErrorBody(error);
  std::string out = "HTTP/1.1 " + std::to_string(status) + " " +
                    ReasonPhrase(status) +
                    "\r\nContent-Type: application/json\r\nContent-Length: " +
                    std::to_string(body.size()) + "\r\nConnection: close\r\n";
  if (status == 503 || status == 429) out += "Retry-After: 1\r\n";
  out += "\r\n" + body;
  return out;
}

int Millis(Clock::duration d) {
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(d);
  return static_cast<int>(std::clamp<long long>(ms.count(), 0, 1 << 30));
}

// Waits until `fd` has `events` or `deadline` passes; false on the latter
// or on an error.
bool WaitFor(int fd, short events, Clock::time_point deadline) {
  for (;;) {
    const Clock::time_point now = Clock::now();
    if (now >= deadline) return false;
    pollfd p{fd, events, 0};
    const int n = ::poll(&p, 1, Millis(deadline - now) + 1);
    if (n > 0) return true;
    if (n < 0 && errno != EINTR) return false;
  }
}

// Writes all of `data` before `deadline`; false if it could not.
bool SendAll(int fd, const char* data, size_t size,
             Clock::time_point deadline) {
  while (size > 0) {
    const ssize_t n = ::send(fd, data, size, MSG_NOSIGNAL);
    if (n > 0) {
      data += n;
      size -= static_cast<size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK) &&
        WaitFor(fd, POLLOUT, deadline)) {
      continue;
    }
    return false;
  }
  return true;
}

void Address(const sockaddr_storage& a, std::string* ip, int* port) {
  char text[INET6_ADDRSTRLEN] = "";
  if (a.ss_family == AF_INET) {
    const auto* v4 = reinterpret_cast<const sockaddr_in*>(&a);
    ::inet_ntop(AF_INET, &v4->sin_addr, text, sizeof(text));
    *port = ntohs(v4->sin_port);
  } else if (a.ss_family == AF_INET6) {
    const auto* v6 = reinterpret_cast<const sockaddr_in6*>(&a);
    if (IN6_IS_ADDR_V4MAPPED(&v6->sin6_addr)) {
      ::inet_ntop(AF_INET, &v6->sin6_addr.s6_addr[12], text, sizeof(text));
    } else {
      ::inet_ntop(AF_INET6, &v6->sin6_addr, text, sizeof(text));
    }
    *port = ntohs(v6->sin6_port);
  }
  *ip = text;
}

// The address of socket `fd`'s other end (`peer`) or its own.
void SocketAddress(int fd, bool peer, std::string* ip, int* port) {
  sockaddr_storage a{};
  socklen_t len = sizeof(a);
  *port = 0;
  ip->clear();
  auto* addr = reinterpret_cast<sockaddr*>(&a);
  if ((peer ? ::getpeername(fd, addr, &len) : ::getsockname(fd, addr, &len)) ==
      0) {
    Address(a, ip, port);
  }
}

}  // namespace

// Ends connections whose answer was written: no more output, what the
// client still sends is read and dropped for a moment, then the socket is
// closed. Closing a socket with unread input resets the connection, and the
// reset can overtake the answer. One thread watches every such socket, so
// that a refusal costs the refusing thread nothing while a slow client
// keeps its socket open.
class Lingerer {
 public:
  Lingerer() : thread_([this] { Loop(); }) {}
  ~Lingerer() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
    }
    thread_.join();
    for (const Entry& e : sockets_) ::close(e.fd);
  }

  void Add(int fd) {
    ::shutdown(fd, SHUT_WR);
    std::lock_guard<std::mutex> lock(mu_);
    if (stop_ || sockets_.size() >= kMaxLingering) {
      ::close(fd);
      return;
    }
    sockets_.push_back({fd, Clock::now() + kLinger, 0});
  }

 private:
  struct Entry {
    int fd;
    Clock::time_point until;
    size_t drained;
  };
  static constexpr size_t kMaxLingering = 4096;

  void Loop() {
    std::vector<Entry> watched;
    std::vector<pollfd> polls;
    for (;;) {
      {
        std::lock_guard<std::mutex> lock(mu_);
        if (stop_) {
          sockets_.insert(sockets_.end(), watched.begin(), watched.end());
          return;
        }
        watched.insert(watched.end(), sockets_.begin(), sockets_.end());
        sockets_.clear();
      }
      polls.clear();
      for (const Entry& e : watched) polls.push_back({e.fd, POLLIN, 0});
      if (!polls.empty()) {
        ::poll(polls.data(), polls.size(), 20);
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      const Clock::time_point now = Clock::now();
      size_t kept = 0;
      for (size_t i = 0; i < watched.size(); ++i) {
        Entry e = watched[i];
        bool done = now >= e.until;
        if (!done && polls[i].revents != 0) {
          char sink[4096];
          const ssize_t n = ::recv(e.fd, sink, sizeof(sink), MSG_DONTWAIT);
          if (n > 0) {
            e.drained += static_cast<size_t>(n);
            done = e.drained >= kMaxLingerBytes;
          } else if (n == 0 || (errno != EAGAIN && errno != EINTR)) {
            done = true;
          }
        }
        if (done) {
          ::close(e.fd);
        } else {
          watched[kept++] = e;
        }
      }
      watched.resize(kept);
    }
  }

  std::mutex mu_;
  std::vector<Entry> sockets_;  // guarded by mu_, new since the last turn
  bool stop_ = false;           // guarded by mu_
  std::thread thread_;
};

namespace {

// The connection's byte stream under httplib's parser, with the deadlines
// of the request being read. One per connection: bytes a client sent ahead
// (pipelining) stay buffered for the next request.
class GuardedStream final : public httplib::Stream {
 public:
  GuardedStream(int fd, const ConnectionLimits& options)
      : fd_(fd), options_(options) {}

  // Waits for the next request's first byte; false when the connection
  // ends, stays idle too long, or `give_up()` says its worker is wanted.
  bool WaitForRequest(bool served_before, const std::function<bool()>& stop,
                      const std::function<bool()>& give_up) {
    if (off_ < len_) return true;
    const Clock::time_point idle_since = Clock::now();
    const Clock::time_point idle_until = idle_since + options_.keep_alive_idle;
    for (;;) {
      if (stop()) return false;
      const Clock::time_point now = Clock::now();
      if (served_before && now - idle_since >= kGiveUpAfter && give_up()) {
        return false;
      }
      if (now >= idle_until) return false;
      if (WaitFor(fd_, POLLIN, std::min(idle_until, now + kIdleSlice))) {
        return true;
      }
    }
  }

  // A request starts: its head's deadline and byte budget.
  void BeginRequest() {
    start_ = Clock::now();
    deadline_ = start_ + options_.header_timeout;
    head_bytes_left_ = options_.max_header_bytes;
    in_head_ = true;
    answer_started_ = false;
    written_ = 0;
  }

  // Bytes written for the request begun last.
  size_t written() const { return written_; }

  // The head is read: the rest of the request has the request's deadline.
  void HeadersDone() {
    in_head_ = false;
    deadline_ = start_ + options_.request_timeout;
  }

  bool failed() const { return failed_; }

  bool is_readable() const override {
    return off_ < len_ || WaitFor(fd_, POLLIN, deadline_);
  }

  bool is_writable() const override {
    return !failed_ && WaitFor(fd_, POLLOUT, WriteDeadline());
  }

  ssize_t read(char* ptr, size_t size) override {
    if (failed_) return -1;
    if (off_ == len_ && !Fill()) return failed_ ? -1 : 0;
    size_t n = std::min(size, len_ - off_);
    if (in_head_) {
      if (head_bytes_left_ == 0) {
        Fail(431, ResourceExhaustedError(
                      "request: head larger than " +
                      std::to_string(options_.max_header_bytes) + " bytes"));
        return -1;
      }
      n = std::min(n, head_bytes_left_);
      head_bytes_left_ -= n;
    }
    std::memcpy(ptr, buffer_ + off_, n);
    off_ += n;
    return static_cast<ssize_t>(n);
  }

  ssize_t write(const char* ptr, size_t size) override {
    if (failed_) return -1;
    // "HTTP/1.1 100 Continue" is not the answer: a deadline may still be
    // answered after it.
    if (!answer_started_ &&
        !(size > 12 && std::memcmp(ptr + 9, "100", 3) == 0)) {
      answer_started_ = true;
      write_deadline_ = Clock::now() + options_.request_timeout;
    }
    if (!SendAll(fd_, ptr, size, WriteDeadline())) {
      failed_ = true;
      return -1;
    }
    written_ += size;
    return static_cast<ssize_t>(size);
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    SocketAddress(fd_, /*peer=*/true, &ip, &port);
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    SocketAddress(fd_, /*peer=*/false, &ip, &port);
  }
  socket_t socket() const override { return fd_; }

 private:
  Clock::time_point WriteDeadline() const {
    return answer_started_ ? write_deadline_
                           : Clock::now() + options_.request_timeout;
  }

  // Reads what the socket has into the empty buffer, waiting up to the
  // request's deadline; false at the end of the stream or on failure.
  bool Fill() {
    off_ = len_ = 0;
    // A client that keeps the socket full is held to the deadline too.
    if (Clock::now() >= deadline_) {
      TimedOut();
      return false;
    }
    for (;;) {
      const ssize_t n = ::recv(fd_, buffer_, sizeof(buffer_), 0);
      if (n > 0) {
        len_ = static_cast<size_t>(n);
        return true;
      }
      if (n == 0) return false;
      if (errno == EINTR) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK) {
        failed_ = true;
        return false;
      }
      if (!WaitFor(fd_, POLLIN, deadline_)) {
        if (Clock::now() >= deadline_) {
          TimedOut();
        } else {
          failed_ = true;
        }
        return false;
      }
    }
  }

  void TimedOut() {
    const auto limit =
        in_head_ ? options_.header_timeout : options_.request_timeout;
    Fail(408, DeadlineExceededError(std::string("request: ") +
                                    (in_head_ ? "head" : "request") +
                                    " not received within " +
                                    std::to_string(limit.count()) + " ms"));
  }

  // Answers `status` if no answer was begun, and ends the connection.
  void Fail(int status, const Status& error) {
    if (!answer_started_) {
      const std::string answer = CannedAnswer(status, error);
      SendAll(fd_, answer.data(), answer.size(), Clock::now() + kLinger);
      answer_started_ = true;
      failed_status_ = status;
    }
    failed_ = true;
  }

 public:
  int failed_status() const { return failed_status_; }

 private:
  const int fd_;
  const ConnectionLimits& options_;
  char buffer_[16 << 10];
  size_t off_ = 0;
  size_t len_ = 0;
  Clock::time_point start_;
  Clock::time_point deadline_ = Clock::time_point::max();
  Clock::time_point write_deadline_;
  size_t head_bytes_left_ = 0;
  size_t written_ = 0;
  bool in_head_ = false;
  bool answer_started_ = false;
  bool failed_ = false;
  int failed_status_ = 0;
};

// What the thread serving a connection knows of it, for OnHeaders.
struct Connection {
  GuardedStream* stream = nullptr;
  std::string peer;
  bool behind_proxy = false;
  // The forwarded client counted for this connection (behind a proxy).
  std::string forwarded;
  bool close_after = false;
};

thread_local Connection* current = nullptr;

// httplib's task queue over the pool.
class PoolQueue final : public httplib::TaskQueue {
 public:
  explicit PoolQueue(const PoolOptions& options) : pool_(options) {}
  void enqueue(std::function<void()> fn) override {
    pool_.Enqueue(std::move(fn));
  }
  void shutdown() override { pool_.Shutdown(); }
  ConnectionPool* pool() { return &pool_; }

 private:
  ConnectionPool pool_;
};

// The client a trusted proxy forwarded: the last X-Forwarded-For entry
// (the one the proxy itself added).
std::string ForwardedClient(const httplib::Request& req) {
  const std::string xff = req.get_header_value("X-Forwarded-For");
  if (xff.empty()) return "";
  const size_t comma = xff.rfind(',');
  std::string last = comma == std::string::npos ? xff : xff.substr(comma + 1);
  const size_t b = last.find_first_not_of(" \t");
  const size_t e = last.find_last_not_of(" \t");
  return b == std::string::npos ? "" : last.substr(b, e - b + 1);
}

}  // namespace

GuardedServer::GuardedServer(ConnectionLimits options,
                             RefusalObserver on_refused)
    : options_(std::move(options)),
      on_refused_(std::move(on_refused)),
      clients_(options_.max_connections_per_client),
      lingerer_(std::make_unique<Lingerer>()) {
  new_task_queue = [this] {
    auto* queue = new PoolQueue(options_.pool);
    pool_ = queue->pool();
    return queue;
  };
}

GuardedServer::~GuardedServer() = default;

bool GuardedServer::IsTrustedProxy(const std::string& peer) const {
  return std::find(options_.trusted_proxies.begin(),
                   options_.trusted_proxies.end(),
                   peer) != options_.trusted_proxies.end();
}

void GuardedServer::Refuse(socket_t sock, int http_status, const Status& error,
                           const std::string& client) {
  const std::string answer = CannedAnswer(http_status, error);
  SendAll(sock, answer.data(), answer.size(), Clock::now() + kLinger);
  if (on_refused_) on_refused_(http_status, error, client);
  lingerer_->Add(sock);
}

bool GuardedServer::process_and_close_socket(socket_t sock) {
  const int flags = ::fcntl(sock, F_GETFL, 0);
  if (flags >= 0) ::fcntl(sock, F_SETFL, flags | O_NONBLOCK);
  Connection connection;
  int port = 0;
  SocketAddress(sock, /*peer=*/true, &connection.peer, &port);
  if (ConnectionPool::Refusing()) {
    Refuse(sock, 503,
           UnavailableError("server: every worker is busy and " +
                            std::to_string(options_.pool.max_waiting) +
                            " connections wait; retry"),
           connection.peer);
    return true;
  }
  connection.behind_proxy = IsTrustedProxy(connection.peer);
  if (!connection.behind_proxy && !clients_.Enter(connection.peer)) {
    Refuse(sock, 429,
           ResourceExhaustedError(
               "connections: " + connection.peer + " has " +
               std::to_string(options_.max_connections_per_client) +
               " open, the most one client may hold"),
           connection.peer);
    return true;
  }
  GuardedStream stream(sock, options_);
  connection.stream = &stream;
  current = &connection;
  bool ok = true;
  size_t left = options_.keep_alive_max;
  const auto stop = [this] { return svr_sock_ == INVALID_SOCKET; };
  // Another connection has waited a while for a worker: an idle one gives
  // its worker up. Not at once, because a client may be sending its next
  // request just then, and a connection closed under it is an error to it.
  const auto wanted = [this] {
    return pool_ != nullptr && pool_->LongestWait() >= kGiveUpAfter;
  };
  bool served_before = false;
  while (left > 0 && stream.WaitForRequest(served_before, stop, wanted)) {
    stream.BeginRequest();
    bool closed = false;
    ok = process_request(stream, /*close_connection=*/left == 1, closed,
                         nullptr);
    served_before = true;
    if (stream.written() >= kTrimAfterBytes) {
      // A large answer (an export) was built on this worker: glibc keeps
      // the freed memory in the worker's arena, and with many workers each
      // export would leave its peak behind in another arena.
      ::malloc_trim(0);
    }
    if (stream.failed() && stream.failed_status() != 0 && on_refused_) {
      on_refused_(
          stream.failed_status(),
          Status(stream.failed_status() == 408 ? StatusCode::kDeadlineExceeded
                                               : StatusCode::kResourceExhausted,
                 "request refused by its limits"),
          connection.forwarded.empty() ? connection.peer
                                       : connection.forwarded);
    }
    if (!ok || closed || stream.failed() || connection.close_after) break;
    --left;
  }
  current = nullptr;
  if (!connection.forwarded.empty()) clients_.Leave(connection.forwarded);
  if (!connection.behind_proxy) clients_.Leave(connection.peer);
  if (stream.failed() || connection.close_after) {
    // A limit cut the request short: the rest of it may be on its way.
    lingerer_->Add(sock);
  } else {
    ::shutdown(sock, SHUT_RDWR);
    ::close(sock);
  }
  return ok;
}

bool GuardedServer::OnHeaders(const httplib::Request& req,
                              httplib::Response& res) {
  Connection* c = current;
  if (c == nullptr) return true;
  c->stream->HeadersDone();
  if (!c->behind_proxy) return true;
  std::string client = ForwardedClient(req);
  if (client.empty()) client = c->peer;
  if (client == c->forwarded) return true;
  if (!c->forwarded.empty()) clients_.Leave(c->forwarded);
  c->forwarded.clear();
  if (!clients_.Enter(client)) {
    const Status error = ResourceExhaustedError(
        "connections: " + client + " has " +
        std::to_string(options_.max_connections_per_client) +
        " open, the most one client may hold");
    res.status = 429;
    res.set_header("Retry-After", "1");
    res.set_header("Connection", "close");
    res.set_content(api::ErrorBody(error), "application/json");
    c->close_after = true;
    if (on_refused_) on_refused_(429, error, client);
    return false;
  }
  c->forwarded = std::move(client);
  return true;
}

void GuardedServer::SetBacklog(int backlog) {
  const socket_t sock = svr_sock_;
  if (sock != INVALID_SOCKET) ::listen(sock, backlog);
}

GuardedHttp::GuardedHttp(ConnectionLimits limits, RefusalObserver on_refused)
    : server_(std::make_unique<GuardedServer>(std::move(limits),
                                              std::move(on_refused))) {}

GuardedHttp::~GuardedHttp() = default;

httplib::Server& GuardedHttp::server() { return *server_; }

bool GuardedHttp::OnHeaders(const httplib::Request& req,
                            httplib::Response& res) {
  return server_->OnHeaders(req, res);
}

void GuardedHttp::SetBacklog(int backlog) { server_->SetBacklog(backlog); }

void GuardedHttp::CloseAfterThisRequest() {
  GuardedServer::CloseAfterThisRequest();
}

void GuardedServer::CloseAfterThisRequest() {
  if (current != nullptr) current->close_after = true;
}

}  // namespace engram::server
