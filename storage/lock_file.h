// An exclusive advisory lock on a file, held for an object's lifetime: the
// lock a process takes beside a SQLite knowledge base so that only one
// process writes it (storage/sqlite_store.h).
//
// The lock is flock(2)'s, on an open file description of its own: a second
// LockFile on the same path is refused whether it is taken by another
// process or by this one, and the kernel releases the lock when the holder
// exits, however it exits (SIGKILL included), so a killed holder never
// blocks the next one. The file keeps the pid of its last holder, for the
// message that names it; it is left in place when the lock is released.
#ifndef ENGRAM_STORAGE_LOCK_FILE_H_
#define ENGRAM_STORAGE_LOCK_FILE_H_

#include <sys/types.h>

#include <memory>
#include <optional>
#include <string>

#include "common/status.h"

namespace engram::storage::internal {

class LockFile {
 public:
  /// Opens (creating, mode 0644) the file at `path`, locks it without
  /// waiting and writes this process's pid into it (when it can: the lock
  /// holds without it). When another holder has
  /// it: FailedPrecondition, with `*holder` set to the pid that holder wrote
  /// (nullopt if it wrote none yet). Unavailable when the file cannot be
  /// created, opened or locked (the message has the system's reason).
  static StatusOr<std::unique_ptr<LockFile>> Acquire(
      const std::string& path, std::optional<pid_t>* holder);

  /// Releases the lock.
  ~LockFile();
  LockFile(const LockFile&) = delete;
  LockFile& operator=(const LockFile&) = delete;

 private:
  explicit LockFile(int fd) : fd_(fd) {}

  const int fd_;
};

}  // namespace engram::storage::internal

#endif  // ENGRAM_STORAGE_LOCK_FILE_H_
