// Replication: keeps one engramd's learners up with the change log of the
// knowledge store it serves, whoever wrote the changes (docs/fleet.md
// "Replication").
//
// Several engramd replicas may serve one PostgreSQL database; each holds
// the learners in memory and changes them only by applying the store's
// change log in id order (KnowledgeService::CatchUp). A Replicator is the
// thread that does it for the changes of other replicas: it waits on the
// store's notification of a commit (KnowledgeStore::WaitForChanges, LISTEN
// on PostgreSQL) or at most `poll_interval`, then catches up. After a lost
// connection it reconnects by itself and catches up by id, so a change is
// never missed, only late. A store only one process serves (SQLite) has no
// notification: the thread then reads the log every `poll_interval`, which
// applies changes that did not come through the service (tokens).
//
// Readiness (GET /readyz): a replica is ready once it has applied, after
// it started, every change the log held when it looked; it stays ready
// afterwards, also while the database is unreachable (it keeps answering
// reads from memory, as every replica does then). A load balancer that
// checks readiness therefore sends nothing to a replica that starts while
// the others serve before it agrees with them.
//
// Thread-safe.
#ifndef ENGRAM_SERVER_REPLICATION_H_
#define ENGRAM_SERVER_REPLICATION_H_

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>

#include "server/knowledge_service.h"
#include "server/log.h"
#include "storage/knowledge_store.h"

namespace engram::server {

struct ReplicationState {
  bool ready = false;
  /// Whether the last read of the change log succeeded.
  bool database_reachable = false;
  /// The change the learners hold, and the newest one the log was seen to
  /// hold.
  int64_t applied_change = 0;
  int64_t seen_change = 0;
  /// The last error reading or applying the log; empty when none.
  std::string last_error;
};

class Replicator {
 public:
  /// @pre every pointer outlives the replicator; `log` may be null.
  Replicator(KnowledgeService* knowledge, storage::KnowledgeStore* store,
             Logger* log,
             std::chrono::milliseconds poll_interval =
                 std::chrono::milliseconds(1000));
  /// Stops the thread.
  ~Replicator();
  Replicator(const Replicator&) = delete;
  Replicator& operator=(const Replicator&) = delete;

  /// Starts the thread; it catches up at once.
  void Start();
  void Stop();

  ReplicationState state() const;

 private:
  void Run();
  // One read of the log's end and a catch-up.
  void Step();

  KnowledgeService* knowledge_;
  storage::KnowledgeStore* store_;
  Logger* log_;
  const std::chrono::milliseconds poll_interval_;
  std::atomic<bool> stop_{false};
  mutable std::mutex mu_;
  std::condition_variable wake_;
  ReplicationState state_;
  std::thread thread_;
};

}  // namespace engram::server

#endif  // ENGRAM_SERVER_REPLICATION_H_
