#include "smoothbeta/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "smoothbeta/error.hpp"

namespace smoothbeta {
namespace {

std::string errno_text(int error) { return std::strerror(error); }

// The temporary file must live in the destination's folder: rename() is only atomic within
// one file system, and a temp file elsewhere (e.g. /tmp) may be on another one.
std::string temp_pattern(const std::string& path) {
  const std::filesystem::path dest(path);
  const std::string name = dest.filename().string();
  const std::filesystem::path folder = dest.parent_path();
  std::string pattern = "." + name + ".tmp-XXXXXX";
  return folder.empty() ? pattern : (folder / pattern).string();
}

// Owns the temporary file until it has been renamed over the destination: if anything fails
// on the way, the destructor closes and removes it, so no stray temp file is left behind.
class TempFile {
 public:
  explicit TempFile(const std::string& dest) : dest_(dest), name_(temp_pattern(dest)) {
    fd_ = ::mkstemp(name_.data());
    if (fd_ < 0) {
      const int error = errno;
      throw FileError(dest_, "cannot create a temporary file next to it: " + errno_text(error));
    }
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  ~TempFile() {
    if (fd_ >= 0) ::close(fd_);
    if (!committed_) ::unlink(name_.c_str());
  }

  void write_all(std::string_view contents) {
    const char* data = contents.data();
    std::size_t left = contents.size();
    while (left > 0) {
      const ssize_t written = ::write(fd_, data, left);
      if (written < 0) {
        if (errno == EINTR) continue;
        fail("cannot write");
      }
      data += written;
      left -= static_cast<std::size_t>(written);
    }
  }

  // mkstemp creates the file with mode 0600; give it the permissions an ordinary file created
  // by this process would get (0666 minus the umask), or those of the file it replaces.
  void set_permissions() {
    mode_t mode = 0;
    struct stat existing {};
    if (::stat(dest_.c_str(), &existing) == 0) {
      mode = existing.st_mode & 07777;
    } else {
      const mode_t mask = ::umask(0);
      ::umask(mask);
      mode = 0666 & ~mask;
    }
    if (::fchmod(fd_, mode) != 0) fail("cannot set the permissions of the temporary file");
  }

  // Data must be on disk before the rename, or a crash could leave an empty file in place of
  // the old one on file systems that reorder metadata and data writes.
  void sync_and_close() {
    if (::fsync(fd_) != 0) fail("cannot flush to disk");
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) fail("cannot close");
  }

  void commit() {
    if (::rename(name_.c_str(), dest_.c_str()) != 0) fail("cannot replace the file");
    committed_ = true;
    // The rename itself lives in the folder; syncing the folder makes it survive a power cut.
    // Best effort: the new file is complete and in place whether or not this succeeds.
    const std::string folder = std::filesystem::path(dest_).parent_path().string();
    const int dir = ::open(folder.empty() ? "." : folder.c_str(), O_RDONLY | O_DIRECTORY);
    if (dir >= 0) {
      ::fsync(dir);
      ::close(dir);
    }
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    const int error = errno;
    throw FileError(dest_, what + ": " + errno_text(error));
  }

  std::string dest_;
  std::string name_;
  int fd_ = -1;
  bool committed_ = false;
};

}  // namespace

void write_file_atomic(const std::string& path, std::string_view contents) {
  if (path.empty()) throw FileError(path, "empty file name");
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw FileError(path, "is a directory, not a file");
  TempFile temp(path);
  temp.write_all(contents);
  temp.set_permissions();
  temp.sync_and_close();
  temp.commit();
}

std::string read_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    const int error = errno;
    throw FileError(path, "cannot open: " + errno_text(error));
  }
  std::string contents;
  char chunk[1 << 16];
  for (;;) {
    const ssize_t got = ::read(fd, chunk, sizeof chunk);
    if (got == 0) break;
    if (got < 0) {
      if (errno == EINTR) continue;
      const int error = errno;  // e.g. EISDIR for a folder
      ::close(fd);
      throw FileError(path, "cannot read: " + errno_text(error));
    }
    contents.append(chunk, static_cast<std::size_t>(got));
  }
  ::close(fd);
  return contents;
}

}  // namespace smoothbeta
