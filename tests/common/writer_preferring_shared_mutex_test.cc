#include "common/writer_preferring_shared_mutex.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <condition_variable>
#include <mutex>
#include <shared_mutex>
#include <thread>
#include <vector>

namespace engram {
namespace {

constexpr int kReaders = 4;
// Reader turns in all; the readers stop after the last.
constexpr int kTurns = 2000;
// Turns taken before the writer starts waiting, so that it arrives while
// the readers already overlap.
constexpr int kWarmUp = 3 * kReaders;

// Readers hold `mu` shared in turns that overlap: turn t's reader takes it
// while turn t-1's still holds it, and turn t-1's lets go only once turn
// t's has it, so that some reader always holds it. A reader that cannot
// take it at once (try_lock_shared fails: a writer holds or waits for it)
// says so and then waits in lock_shared, and its predecessor lets go
// without waiting for it. After kWarmUp turns a writer asks for the lock;
// returns how many reader turns began between its asking and its getting
// it, and the turn that held `mu` last before it got it (kTurns - 1 if only
// the end of the readers let it in).
struct WriterWait {
  int turns = 0;
  int got_after = 0;
};
template <typename Mutex>
WriterWait ReaderTurnsBeforeTheWriter() {
  Mutex mu;
  std::mutex m;
  std::condition_variable cv;
  int holding = -1;  // The newest turn whose reader holds `mu`.
  int blocked = -1;  // The newest turn whose reader found `mu` unavailable.
  int writer_asked_at = -1;
  int writer_got_at = -1;

  auto reader = [&](int first) {
    for (int t = first; t < kTurns; t += kReaders) {
      {
        std::unique_lock<std::mutex> l(m);
        cv.wait(l, [&] { return holding >= t - 1 || blocked >= t - 1; });
      }
      if (!mu.try_lock_shared()) {
        {
          std::lock_guard<std::mutex> l(m);
          blocked = t;
        }
        cv.notify_all();
        mu.lock_shared();
      }
      {
        std::lock_guard<std::mutex> l(m);
        holding = std::max(holding, t);
      }
      cv.notify_all();
      {
        std::unique_lock<std::mutex> l(m);
        cv.wait(l, [&] {
          return t + 1 >= kTurns || holding >= t + 1 || blocked >= t + 1;
        });
      }
      mu.unlock_shared();
    }
  };
  std::vector<std::thread> readers;
  for (int r = 0; r < kReaders; ++r) readers.emplace_back(reader, r);
  std::thread writer([&] {
    {
      std::unique_lock<std::mutex> l(m);
      cv.wait(l, [&] { return holding >= kWarmUp; });
      writer_asked_at = holding;
    }
    mu.lock();
    {
      std::lock_guard<std::mutex> l(m);
      writer_got_at = holding;
    }
    mu.unlock();
  });
  writer.join();
  for (std::thread& t : readers) t.join();
  return {writer_got_at - writer_asked_at, writer_got_at};
}

// A steady stream of recognitions and plans held the knowledge service's
// std::shared_mutex shared in overlapping turns, and a teach waiting for it
// exclusively never got it while the stream lasted.
TEST(WriterPreferringSharedMutexTest, OverlappingReadersDoNotStarveAWriter) {
  const WriterWait wait =
      ReaderTurnsBeforeTheWriter<WriterPreferringSharedMutex>();
  // The writer waits for the turns already begun when it asked, not more.
  EXPECT_LE(wait.turns, 2 * kReaders);
  EXPECT_LT(wait.got_after, kTurns - 1);
}

#ifdef __GLIBC__
// What the test above guards against: with std::shared_mutex (glibc's
// reader-preferring rwlock) the same writer waits for every reader turn.
TEST(WriterPreferringSharedMutexTest, StdSharedMutexLetsReadersStarveAWriter) {
  const WriterWait wait = ReaderTurnsBeforeTheWriter<std::shared_mutex>();
  EXPECT_EQ(wait.got_after, kTurns - 1);
  EXPECT_GT(wait.turns, 2 * kReaders);
}
#endif

TEST(WriterPreferringSharedMutexTest, ReadersShareAndAWriterExcludes) {
  WriterPreferringSharedMutex mu;
  {
    std::shared_lock<WriterPreferringSharedMutex> a(mu);
    std::shared_lock<WriterPreferringSharedMutex> b(mu, std::try_to_lock);
    EXPECT_TRUE(b.owns_lock());
    EXPECT_FALSE(mu.try_lock());
  }
  {
    std::unique_lock<WriterPreferringSharedMutex> w(mu);
    EXPECT_FALSE(mu.try_lock_shared());
  }
  EXPECT_TRUE(mu.try_lock_shared());
  mu.unlock_shared();
}

}  // namespace
}  // namespace engram
