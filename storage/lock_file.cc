#include "storage/lock_file.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace engram::storage::internal {
namespace {

Status SystemError(const std::string& what, const std::string& path) {
  return UnavailableError(what + " " + path + ": " + std::strerror(errno));
}

// The pid a holder wrote into `fd`'s file, if it wrote one.
std::optional<pid_t> ReadHolder(int fd) {
  char text[32] = {};
  const ssize_t n = pread(fd, text, sizeof text - 1, 0);
  if (n <= 0) return std::nullopt;
  char* end = nullptr;
  const long pid = std::strtol(text, &end, 10);
  if (end == text || pid <= 0) return std::nullopt;
  return static_cast<pid_t>(pid);
}

}  // namespace

StatusOr<std::unique_ptr<LockFile>> LockFile::Acquire(
    const std::string& path, std::optional<pid_t>* holder) {
  *holder = std::nullopt;
  const int fd = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return SystemError("cannot open the lock file", path);
  std::unique_ptr<LockFile> lock(new LockFile(fd));
  while (flock(fd, LOCK_EX | LOCK_NB) != 0) {
    if (errno == EINTR) continue;
    if (errno == EWOULDBLOCK) {
      *holder = ReadHolder(fd);
      return FailedPreconditionError(path + " is locked by another holder");
    }
    return SystemError("cannot lock", path);
  }
  // The pid is for the message of the next one refused: the lock holds
  // without it (a full disk may keep it from being written).
  const std::string pid = std::to_string(getpid()) + "\n";
  if (ftruncate(fd, 0) == 0) {
    const ssize_t written = pwrite(fd, pid.data(), pid.size(), 0);
    (void)written;
  }
  return lock;
}

LockFile::~LockFile() { close(fd_); }

}  // namespace engram::storage::internal
