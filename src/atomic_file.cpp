#include "smoothbeta/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <utility>

#include "smoothbeta/error.hpp"
#include "smoothbeta/limits.hpp"

namespace smoothbeta {
namespace {

std::string errno_text(int error) { return std::strerror(error); }

// The temporary file must live in the destination's folder: rename() is only atomic within
// one file system, and a temp file elsewhere (e.g. /tmp) may be on another one. Its name is
// ".<name>.tmp-<pid>-XXXXXX": hidden, telling whose it is, and, with <name> shortened where
// needed, within the 255 bytes a file name may have (a destination's name may use them all).
struct TempName {
  std::filesystem::path folder;
  std::string prefix;   // ".<name>.tmp-", shared by every writer of the destination
  std::string pattern;  // the path given to mkstemp
};

constexpr std::size_t kNameMax = 255;  // NAME_MAX of Linux's file systems

TempName temp_name(const std::string& path) {
  const std::filesystem::path dest(path);
  TempName t;
  t.folder = dest.parent_path();
  const std::string own = std::to_string(::getpid()) + "-XXXXXX";
  std::string name = dest.filename().string();
  const std::size_t room = kNameMax - (1 + 5 + 20 + 1 + 6);  // ".", ".tmp-", a pid, "-", XXXXXX
  if (name.size() > room) name.resize(room);
  t.prefix = "." + name + ".tmp-";
  const std::string file = t.prefix + own;
  t.pattern = t.folder.empty() ? file : (t.folder / file).string();
  return t;
}

// Temporary files of the same destination left by a writer that was killed (SIGKILL, a power
// cut) before it could remove its own: those whose process no longer exists are removed, so a
// later write cleans up after a crashed one. A live writer's file is left alone. (The process
// id means nothing to another machine: on a folder that several machines share, a file of a
// writer elsewhere whose id is free here would be removed; docs/RELIABILITY.md.)
void remove_stale_temps(const TempName& t) {
  std::error_code ec;
  const std::filesystem::path folder = t.folder.empty() ? "." : t.folder;
  for (std::filesystem::directory_iterator it(folder, ec), end; !ec && it != end;
       it.increment(ec)) {
    const std::string file = it->path().filename().string();
    if (file.compare(0, t.prefix.size(), t.prefix) != 0) continue;
    // What follows the prefix must be "<pid>-" and six characters, as mkstemp makes them.
    const std::string rest = file.substr(t.prefix.size());
    const std::size_t dash = rest.find('-');
    if (dash == 0 || dash == std::string::npos || rest.size() != dash + 7) continue;
    if (rest.find_first_not_of("0123456789") != dash) continue;
    const long pid = std::strtol(rest.substr(0, dash).c_str(), nullptr, 10);
    if (pid <= 0 || pid == ::getpid()) continue;
    if (::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH)
      std::filesystem::remove(it->path(), ec);
    ec.clear();
  }
}

void write_to_descriptor(int fd, const std::string& path, std::string_view contents) {
  const char* data = contents.data();
  std::size_t left = contents.size();
  while (left > 0) {
    const ssize_t written = ::write(fd, data, left);
    if (written < 0) {
      if (errno == EINTR) continue;
      const int error = errno;
      throw FileError(path, "cannot write: " + errno_text(error));
    }
    data += written;
    left -= static_cast<std::size_t>(written);
  }
}

// Owns the temporary file until it has been renamed over the destination: if anything fails
// on the way, the destructor closes and removes it, so no stray temp file is left behind.
class TempFile {
 public:
  explicit TempFile(const std::string& dest) : dest_(dest) {
    const TempName t = temp_name(dest);
    remove_stale_temps(t);
    name_ = t.pattern;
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

  void write_all(std::string_view contents) { write_to_descriptor(fd_, dest_, contents); }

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

// The standard streams and this process's file descriptors by name (/dev/stdout, /dev/fd/3,
// /proc/self/fd/1): the descriptor itself, written as it is, as a shell's redirection is.
// Replacing the file behind one would drop what it held before (a `>>`, or a header the same
// shell wrote), and opening the name again would start at its beginning. -1 for other paths.
int descriptor_named(const std::string& path) {
  if (path == "/dev/stdout") return STDOUT_FILENO;
  if (path == "/dev/stderr") return STDERR_FILENO;
  for (const char* prefix : {"/dev/fd/", "/proc/self/fd/"}) {
    const std::size_t length = std::strlen(prefix);
    if (path.compare(0, length, prefix) != 0 || path.size() == length || path.size() > length + 9)
      continue;
    int fd = 0;
    for (std::size_t i = length; i < path.size(); ++i) {
      if (path[i] < '0' || path[i] > '9') return -1;
      fd = fd * 10 + (path[i] - '0');
    }
    return fd;
  }
  return -1;
}

// Writes to an existing node without creating, truncating or replacing it: a character device
// (/dev/null; /dev/full then fails with ENOSPC) or a pipe. There is nothing to make atomic: a
// reader sees the bytes as they come.
void write_in_place(const std::string& path, std::string_view contents) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) {
    const int error = errno;
    throw FileError(path, "cannot open for writing: " + errno_text(error));
  }
  try {
    write_to_descriptor(fd, path, contents);
  } catch (...) {
    ::close(fd);
    throw;
  }
  if (::close(fd) != 0) {
    const int error = errno;
    throw FileError(path, "cannot write: " + errno_text(error));
  }
}

// The file a write to `path` replaces: through symbolic links to the file they name (as cp,
// editors and numpy write through them), so that a link keeps pointing where it did, also
// when what it names does not exist yet.
std::string link_target(const std::string& path) {
  std::filesystem::path p(path);
  for (int hops = 0; hops < 40; ++hops) {
    struct stat st {};
    if (::lstat(p.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return p.string();
    std::error_code ec;
    const std::filesystem::path target = std::filesystem::read_symlink(p, ec);
    if (ec) throw FileError(path, "cannot read the symbolic link: " + ec.message());
    p = target.is_absolute() ? target : p.parent_path() / target;
  }
  throw FileError(path, "too many levels of symbolic links");
}

}  // namespace

// One destination of a write, prepared: either a temporary file written and flushed next to
// the file it will replace, or, for what is written in place, the bytes to write.
struct AtomicFiles::Staged {
  std::unique_ptr<TempFile> temp;
  std::string in_place;  // a device, pipe or descriptor name; empty for a replaced file
  std::string contents;  // for in_place only
};

namespace {

// Whether `path` is written in place rather than replaced: a descriptor's name, or an existing
// node that is not a regular file (only a regular file is replaced by the rename; anything else
// keeps being what it is). FileError for what cannot be written at all.
bool written_in_place(const std::string& path) {
  if (path.empty()) throw FileError(path, "empty file name");
  if (const int fd = descriptor_named(path); fd >= 0) {
    if (::fcntl(fd, F_GETFD) < 0) throw FileError(path, "no such open file descriptor");
    return true;
  }
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || S_ISREG(st.st_mode)) return false;
  if (S_ISDIR(st.st_mode)) throw FileError(path, "is a directory, not a file");
  if (!S_ISCHR(st.st_mode) && !S_ISFIFO(st.st_mode))
    throw FileError(path, std::string("is a ") + (S_ISBLK(st.st_mode) ? "block device" : "socket") +
                              ", not a file: outputs are regular files, character devices "
                              "(/dev/null) or pipes");
  return true;
}

void write_to_node(const std::string& path, std::string_view contents) {
  if (const int fd = descriptor_named(path); fd >= 0)
    write_to_descriptor(fd, path, contents);
  else
    write_in_place(path, contents);
}

// A temporary file next to the file `path` names, written and flushed.
std::unique_ptr<TempFile> prepared(const std::string& path, std::string_view contents) {
  auto temp = std::make_unique<TempFile>(link_target(path));
  temp->write_all(contents);
  temp->set_permissions();
  temp->sync_and_close();
  return temp;
}

}  // namespace

AtomicFiles::AtomicFiles() = default;
AtomicFiles::~AtomicFiles() = default;  // removes the temporary files of an uncommitted set

void AtomicFiles::add(const std::string& path, std::string_view contents) {
  Staged staged;
  if (written_in_place(path)) {
    staged.in_place = path;
    staged.contents.assign(contents);
  } else {
    staged.temp = prepared(path, contents);
  }
  staged_.push_back(std::move(staged));
}

void AtomicFiles::commit() {
  // What is written in place can fail on its own (a full device, a closed pipe): first, while
  // every replaced file is still as it was. The renames of prepared files come last.
  for (const Staged& s : staged_)
    if (!s.in_place.empty()) write_to_node(s.in_place, s.contents);
  for (Staged& s : staged_)
    if (s.temp) s.temp->commit();
  staged_.clear();
}

void write_file_atomic(const std::string& path, std::string_view contents) {
  if (written_in_place(path)) return write_to_node(path, contents);  // no copy of the bytes
  prepared(path, contents)->commit();
}

std::string read_file(const std::string& path, FileContents kind) {
  const std::uint64_t limit = input_limits().max_file_bytes;
  const auto too_large = [&](const std::string& what) {
    return FileError(path, what + " the input limit of " + size_text(limit) +
                               " (InputLimits::max_file_bytes; --max-input-bytes)");
  };
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    const int error = errno;
    throw FileError(path, "cannot open: " + errno_text(error));
  }
  struct stat st {};
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) &&
      static_cast<std::uint64_t>(st.st_size) > limit) {
    ::close(fd);
    throw too_large("is " + size_text(static_cast<std::uint64_t>(st.st_size)) + ", more than");
  }
  // A pipe or a device has no size to check first: it is read until it ends or passes the limit.
  std::string contents;
  if (S_ISREG(st.st_mode)) contents.reserve(static_cast<std::size_t>(st.st_size));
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
    if (kind == FileContents::kText && !S_ISREG(st.st_mode)) {
      const auto* nul =
          static_cast<const char*>(std::memchr(chunk, '\0', static_cast<std::size_t>(got)));
      if (nul != nullptr) {
        ::close(fd);
        const std::size_t at = contents.size() + static_cast<std::size_t>(nul - chunk);
        throw FileError(path, "byte " + std::to_string(at) +
                                  " is a NUL byte, which no text holds: not a text file");
      }
    }
    if (contents.size() + static_cast<std::size_t>(got) > limit) {
      ::close(fd);
      throw too_large("is longer than");
    }
    contents.append(chunk, static_cast<std::size_t>(got));
  }
  ::close(fd);
  return contents;
}

}  // namespace smoothbeta
