#include "server/replication.h"

#include <algorithm>
#include <utility>

namespace engram::server {
namespace {

// How long one wait for a notification lasts: what Stop may take.
constexpr int kWaitMs = 250;

}  // namespace

Replicator::Replicator(KnowledgeService* knowledge,
                       storage::KnowledgeStore* store, Logger* log,
                       std::chrono::milliseconds poll_interval)
    : knowledge_(knowledge),
      store_(store),
      log_(log),
      poll_interval_(poll_interval) {}

Replicator::~Replicator() { Stop(); }

void Replicator::Start() {
  if (thread_.joinable()) return;
  stop_ = false;
  thread_ = std::thread([this] { Run(); });
}

void Replicator::Stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

ReplicationState Replicator::state() const {
  std::lock_guard<std::mutex> lock(mu_);
  ReplicationState s = state_;
  s.applied_change = knowledge_->applied_change();
  return s;
}

void Replicator::Step() {
  // The log's end first: once the learners hold it, every change
  // committed before this look is applied.
  StatusOr<int64_t> last = store_->LastChange();
  // Woken by this replica's own commits too, which its writes have
  // applied already: read the log only when it holds more.
  Status caught = !last.ok()                             ? last.status()
                  : *last > knowledge_->applied_change() ? knowledge_->CatchUp()
                                                         : OkStatus();
  const int64_t applied = knowledge_->applied_change();
  std::lock_guard<std::mutex> lock(mu_);
  // Whether the previous look failed: its coming back is worth a line.
  const bool was_failing = !state_.last_error.empty();
  state_.database_reachable = caught.ok();
  if (last.ok()) state_.seen_change = std::max(state_.seen_change, *last);
  if (caught.ok()) {
    state_.last_error.clear();
    if (applied >= *last && !state_.ready) {
      state_.ready = true;
      if (log_ != nullptr) {
        log_->Info("ready", {{"applied_change", applied}});
      }
    }
    if (was_failing && log_ != nullptr) {
      log_->Info("change_log_reachable", {{"applied_change", applied}});
    }
  } else {
    if (log_ != nullptr && caught.ToString() != state_.last_error) {
      log_->Log("warn", "change_log_unreachable",
                {{"status", caught.ToString()},
                 {"applied_change", applied},
                 {"message",
                  "answering from memory; writes get 503 until the "
                  "database is back"}});
    }
    state_.last_error = caught.ToString();
  }
}

void Replicator::Run() {
  while (true) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (stop_) return;
    }
    Step();
    const Status waited = store_->WaitForChanges(kWaitMs);
    if (waited.code() == StatusCode::kUnimplemented) {
      std::unique_lock<std::mutex> lock(mu_);
      wake_.wait_for(lock, poll_interval_, [this] { return stop_.load(); });
    }
  }
}

}  // namespace engram::server
