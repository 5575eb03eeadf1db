#include "write_turns.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <thread>

namespace smoothbeta::internal {
namespace {

constexpr off_t kWaitingByte = 0;
constexpr off_t kPresentByte = 1;

// One byte's open-file-description lock: F_RDLCK, F_WRLCK or F_UNLCK.
bool set_lock(int fd, off_t byte, short type, bool block) noexcept {
  struct flock lock {};
  lock.l_type = type;
  lock.l_whence = SEEK_SET;
  lock.l_start = byte;
  lock.l_len = 1;
  for (;;) {
    if (::fcntl(fd, block ? F_OFD_SETLKW : F_OFD_SETLK, &lock) == 0) return true;
    if (errno != EINTR) return false;
  }
}

bool same_file(int fd, const std::string& path) noexcept {
  struct stat by_fd {};
  struct stat by_path {};
  return ::fstat(fd, &by_fd) == 0 && ::stat(path.c_str(), &by_path) == 0 &&
         by_fd.st_dev == by_path.st_dev && by_fd.st_ino == by_path.st_ino;
}

}  // namespace

WriteTurns::WriteTurns(const std::string& database_path) : path_(database_path + "-wait") {
  // A closing connection may remove the file between our open and our presence lock; then the
  // path names a new file (or none) and we open again, so that all connections share one file.
  for (int attempt = 0; attempt < 8; ++attempt) {
    const int fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
    if (fd < 0) return;
    if (!set_lock(fd, kPresentByte, F_RDLCK, true)) {  // e.g. no OFD locks on this filesystem
      ::close(fd);
      return;
    }
    if (same_file(fd, path_)) {
      fd_ = fd;
      return;
    }
    ::close(fd);
  }
}

WriteTurns::~WriteTurns() {
  if (fd_ < 0) return;
  stop_waiting();
  // An exclusive lock on the presence byte is granted only when no other connection holds it.
  if (set_lock(fd_, kPresentByte, F_WRLCK, false)) ::unlink(path_.c_str());
  ::close(fd_);  // drops this description's locks
}

void WriteTurns::start_waiting() noexcept {
  if (fd_ >= 0 && !waiting_) waiting_ = set_lock(fd_, kWaitingByte, F_RDLCK, false);
}

void WriteTurns::stop_waiting() noexcept {
  if (fd_ >= 0 && waiting_) {
    set_lock(fd_, kWaitingByte, F_UNLCK, false);
    waiting_ = false;
  }
}

bool WriteTurns::others_waiting() const noexcept {
  if (fd_ < 0) return false;
  // F_OFD_GETLK reports a lock that would conflict with this one, held by another description;
  // our own waiting lock never counts.
  struct flock probe {};
  probe.l_type = F_WRLCK;
  probe.l_whence = SEEK_SET;
  probe.l_start = kWaitingByte;
  probe.l_len = 1;
  return ::fcntl(fd_, F_OFD_GETLK, &probe) == 0 && probe.l_type != F_UNLCK;
}

void WriteTurns::let_waiters_in(double max_seconds) const noexcept {
  if (fd_ < 0 || !(max_seconds > 0.0)) return;
  const auto start = std::chrono::steady_clock::now();
  const std::chrono::duration<double> limit(max_seconds);
  while (others_waiting() && std::chrono::steady_clock::now() - start < limit)
    std::this_thread::sleep_for(std::chrono::microseconds(100));
}

}  // namespace smoothbeta::internal
