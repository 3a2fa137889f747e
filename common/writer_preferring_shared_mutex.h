// WriterPreferringSharedMutex: a shared mutex under which a waiting writer
// goes before readers that arrive after it.
//
// std::shared_mutex is glibc's pthread rwlock with its default kind,
// PTHREAD_RWLOCK_PREFER_READER_NP: a reader gets the lock whenever readers
// hold it, even while a writer waits. Readers that overlap (each arriving
// before the last one leaves, as a steady stream of recognitions and plans
// does) then keep it shared forever, and the writer (a teach) never gets
// in. This is the same rwlock of the kind
// PTHREAD_RWLOCK_PREFER_WRITER_NONRECURSIVE_NP: once a writer waits, new
// readers wait behind it, and it gets the lock as soon as the readers that
// hold it leave. Its fast paths are those of std::shared_mutex (one atomic
// operation to lock or unlock when nobody waits), so a reader pays nothing
// more.
//
// The price of preferring writers is that a steady stream of writers would
// starve the readers; the knowledge service's writers are serialised before
// they reach this lock (one durable commit at a time), so at most one waits.
// Not recursive: a thread that holds it shared must not take it shared again
// (with a writer waiting in between, that deadlocks).
//
// Meets the SharedMutex requirements: std::unique_lock and std::shared_lock
// take it. Thread-safe.
#ifndef ENGRAM_COMMON_WRITER_PREFERRING_SHARED_MUTEX_H_
#define ENGRAM_COMMON_WRITER_PREFERRING_SHARED_MUTEX_H_

#include <pthread.h>

#include "common/check.h"

namespace engram {

class WriterPreferringSharedMutex {
 public:
  WriterPreferringSharedMutex() {
    pthread_rwlockattr_t attr;
    KS_CHECK(pthread_rwlockattr_init(&attr) == 0);
    KS_CHECK(pthread_rwlockattr_setkind_np(
                 &attr, PTHREAD_RWLOCK_PREFER_WRITER_NONRECURSIVE_NP) == 0);
    KS_CHECK(pthread_rwlock_init(&rw_, &attr) == 0);
    pthread_rwlockattr_destroy(&attr);
  }
  ~WriterPreferringSharedMutex() { pthread_rwlock_destroy(&rw_); }
  WriterPreferringSharedMutex(const WriterPreferringSharedMutex&) = delete;
  WriterPreferringSharedMutex& operator=(const WriterPreferringSharedMutex&) =
      delete;

  /// Exclusive. @pre the calling thread holds it in no way.
  void lock() { KS_CHECK(pthread_rwlock_wrlock(&rw_) == 0); }
  bool try_lock() { return pthread_rwlock_trywrlock(&rw_) == 0; }
  void unlock() { pthread_rwlock_unlock(&rw_); }

  /// Shared; waits while a writer holds it or waits for it. @pre the calling
  /// thread holds it in no way.
  void lock_shared() { KS_CHECK(pthread_rwlock_rdlock(&rw_) == 0); }
  /// False while a writer holds it or waits for it.
  bool try_lock_shared() { return pthread_rwlock_tryrdlock(&rw_) == 0; }
  void unlock_shared() { pthread_rwlock_unlock(&rw_); }

 private:
  pthread_rwlock_t rw_;
};

}  // namespace engram

#endif  // ENGRAM_COMMON_WRITER_PREFERRING_SHARED_MUTEX_H_
