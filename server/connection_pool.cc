#include "server/connection_pool.h"

#include <utility>

namespace engram::server {
namespace {

thread_local bool refusing = false;

}  // namespace

ConnectionPool::ConnectionPool(PoolOptions options) : options_(options) {
  for (int i = 0; i < options_.workers; ++i) {
    threads_.emplace_back([this] { WorkerLoop(); });
  }
  for (int i = 0; i < options_.refusers; ++i) {
    threads_.emplace_back([this] { RefuserLoop(); });
  }
}

ConnectionPool::~ConnectionPool() { Shutdown(); }

void ConnectionPool::Enqueue(std::function<void()> connection) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (idle_ + static_cast<size_t>(options_.max_waiting) > waiting_.size()) {
      waiting_.push_back({std::move(connection), Clock::now()});
      NoteFirstWaiting();
      work_ready_.notify_one();
      return;
    }
    to_refuse_.push_back(std::move(connection));
  }
  refusal_ready_.notify_one();
}

void ConnectionPool::Shutdown() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (shutting_down_) return;
    shutting_down_ = true;
  }
  work_ready_.notify_all();
  refusal_ready_.notify_all();
  for (std::thread& t : threads_) t.join();
  threads_.clear();
}

std::chrono::milliseconds ConnectionPool::LongestWait() const {
  const Clock::rep since = first_waiting_since_;
  if (since == kNoneWaiting) return std::chrono::milliseconds(0);
  return std::chrono::duration_cast<std::chrono::milliseconds>(
      Clock::now() - Clock::time_point(Clock::duration(since)));
}

void ConnectionPool::NoteFirstWaiting() {
  first_waiting_since_ =
      waiting_.empty() ? kNoneWaiting
                       : waiting_.front().since.time_since_epoch().count();
}

bool ConnectionPool::Refusing() { return refusing; }

void ConnectionPool::WorkerLoop() {
  for (;;) {
    std::function<void()> connection;
    {
      std::unique_lock<std::mutex> lock(mu_);
      ++idle_;
      work_ready_.wait(lock,
                       [this] { return shutting_down_ || !waiting_.empty(); });
      --idle_;
      if (waiting_.empty()) return;  // shutting down, nothing left
      connection = std::move(waiting_.front().connection);
      waiting_.pop_front();
      NoteFirstWaiting();
    }
    connection();
  }
}

void ConnectionPool::RefuserLoop() {
  refusing = true;
  // Often enough that a connection is refused soon after max_wait.
  const auto sweep = std::chrono::milliseconds(50);
  for (;;) {
    std::function<void()> connection;
    {
      std::unique_lock<std::mutex> lock(mu_);
      refusal_ready_.wait_for(lock, sweep, [this] {
        return shutting_down_ || !to_refuse_.empty();
      });
      // Connections that waited too long for a worker: every worker is
      // held, or one would have taken them.
      const Clock::time_point now = Clock::now();
      while (!waiting_.empty() &&
             now - waiting_.front().since > options_.max_wait) {
        to_refuse_.push_back(std::move(waiting_.front().connection));
        waiting_.pop_front();
      }
      NoteFirstWaiting();
      if (to_refuse_.empty()) {
        if (shutting_down_) return;
        continue;
      }
      connection = std::move(to_refuse_.front());
      to_refuse_.pop_front();
    }
    connection();
  }
}

bool ClientCounter::Enter(const std::string& client) {
  std::lock_guard<std::mutex> lock(mu_);
  int& open = open_[client];
  if (open >= max_) {
    if (open == 0) open_.erase(client);
    return false;
  }
  ++open;
  return true;
}

void ClientCounter::Leave(const std::string& client) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = open_.find(client);
  if (it == open_.end()) return;
  if (--it->second == 0) open_.erase(it);
}

}  // namespace engram::server
