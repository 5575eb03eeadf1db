#include "smoothbeta/atomic_file.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>

#include "smoothbeta/error.hpp"
#include "test_util.hpp"

namespace smoothbeta {
namespace {

namespace fs = std::filesystem;

// Read with the standard library, not with read_file, so the writer is checked independently.
std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::size_t entries_in(const std::string& dir) {
  return static_cast<std::size_t>(
      std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

std::string binary_bytes() {
  std::string bytes;
  for (int i = 0; i < 3000; ++i) bytes += static_cast<char>((i * 37) & 0xFF);  // NULs included
  return bytes;
}

TEST(AtomicFile, WritesExactBytesAndLeavesNoTemporaryFile) {
  const std::string dir = testing::temp_dir("atomic");
  const std::string path = dir + "/out.bin";
  const std::string bytes = binary_bytes();
  write_file_atomic(path, bytes);
  EXPECT_EQ(slurp(path), bytes);
  EXPECT_EQ(read_file(path), bytes);
  EXPECT_EQ(entries_in(dir), 1u);
}

TEST(AtomicFile, EmptyContentsGiveAnEmptyFile) {
  const std::string path = testing::temp_dir("atomic") + "/empty";
  write_file_atomic(path, "");
  EXPECT_TRUE(fs::exists(path));
  EXPECT_EQ(fs::file_size(path), 0u);
  EXPECT_EQ(read_file(path), "");
}

TEST(AtomicFile, ReplacesAnExistingFileAndKeepsItsPermissions) {
  const std::string dir = testing::temp_dir("atomic");
  const std::string path = dir + "/model";
  write_file_atomic(path, "old contents, longer than the new ones");
  ASSERT_EQ(::chmod(path.c_str(), 0640), 0);
  write_file_atomic(path, "new");
  EXPECT_EQ(slurp(path), "new");
  struct stat info {};
  ASSERT_EQ(::stat(path.c_str(), &info), 0);
  EXPECT_EQ(info.st_mode & 07777, 0640u);
  EXPECT_EQ(entries_in(dir), 1u);
}

TEST(AtomicFile, NewFileGetsOrdinaryPermissions) {
  // mkstemp makes 0600 files; a result file should be as readable as any other.
  const std::string path = testing::temp_dir("atomic") + "/fresh";
  const mode_t mask = ::umask(022);
  write_file_atomic(path, "x");
  ::umask(mask);
  struct stat info {};
  ASSERT_EQ(::stat(path.c_str(), &info), 0);
  EXPECT_EQ(info.st_mode & 07777, 0644u);
}

TEST(AtomicFile, RelativePathInTheCurrentFolder) {
  const std::string dir = testing::temp_dir("atomic");
  const fs::path before = fs::current_path();
  fs::current_path(dir);
  write_file_atomic("relative.txt", "abc");
  fs::current_path(before);
  EXPECT_EQ(slurp(dir + "/relative.txt"), "abc");
}

TEST(AtomicFile, MissingFolderIsAFileErrorNamingThePath) {
  const std::string path = testing::temp_dir("atomic") + "/no/such/folder/out.csv";
  try {
    write_file_atomic(path, "data");
    FAIL() << "expected FileError";
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), path);
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No such file or directory"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(path));
}

TEST(AtomicFile, DirectoryAsDestinationIsRefused) {
  const std::string dir = testing::temp_dir("atomic");
  EXPECT_THROW(write_file_atomic(dir, "data"), FileError);
  EXPECT_TRUE(fs::is_directory(dir));
  EXPECT_THROW(write_file_atomic("", "data"), FileError);
}

// A write that fails half-way (here: the file-size limit is hit, which stops even root) must
// leave the old destination exactly as it was and remove its temporary file.
TEST(AtomicFile, FailedWriteLeavesTheDestinationUntouched) {
  const std::string dir = testing::temp_dir("atomic");
  const std::string path = dir + "/precious";
  write_file_atomic(path, "the old, complete contents");

  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);  // EFBIG instead of a signal
  rlimit old_limit{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old_limit), 0);
  rlimit small = old_limit;
  small.rlim_cur = 4096;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  bool threw = false;
  try {
    write_file_atomic(path, std::string(100000, 'x'));
  } catch (const FileError& e) {
    threw = true;
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("too large"), std::string::npos) << e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &old_limit);
  std::signal(SIGXFSZ, old_handler);

  EXPECT_TRUE(threw);
  EXPECT_EQ(slurp(path), "the old, complete contents");
  EXPECT_EQ(entries_in(dir), 1u) << "the temporary file was left behind";
}

mode_t kind_of(const std::string& path) {
  struct stat st {};
  EXPECT_EQ(::lstat(path.c_str(), &st), 0) << path;
  return st.st_mode & S_IFMT;
}

// The message of the FileError a write to `path` throws ("" if none).
std::string write_error(const std::string& path, const std::string& contents) {
  try {
    write_file_atomic(path, contents);
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), path);
    return e.what();
  }
  return "";
}

TEST(AtomicFile, WritesThroughSymbolicLinks) {
  const std::string dir = testing::temp_dir("atomic_links");
  std::ofstream(dir + "/target.csv") << "old\n";
  fs::create_symlink("target.csv", dir + "/link.csv");  // relative, as ln -s makes it
  fs::create_symlink(dir + "/link.csv", dir + "/chain.csv");
  write_file_atomic(dir + "/chain.csv", "new\n");
  EXPECT_EQ(kind_of(dir + "/chain.csv"), S_IFLNK);
  EXPECT_EQ(kind_of(dir + "/link.csv"), S_IFLNK);
  EXPECT_EQ(kind_of(dir + "/target.csv"), S_IFREG);
  EXPECT_EQ(slurp(dir + "/target.csv"), "new\n");
  // A link to a file that does not exist yet: the file is created where the link points.
  fs::create_symlink("later.csv", dir + "/dangling.csv");
  write_file_atomic(dir + "/dangling.csv", "made\n");
  EXPECT_EQ(kind_of(dir + "/dangling.csv"), S_IFLNK);
  EXPECT_EQ(slurp(dir + "/later.csv"), "made\n");
  EXPECT_EQ(entries_in(dir), 5u);  // no temporary file left
}

// Device nodes are made in a temporary folder (root only), never the system's own.
TEST(AtomicFile, CharacterDevicesAreWrittenInPlace) {
  const std::string dir = testing::temp_dir("atomic_devices");
  const std::string null = dir + "/null", full = dir + "/full";
  if (::mknod(null.c_str(), S_IFCHR | 0666, makedev(1, 3)) != 0 ||
      ::mknod(full.c_str(), S_IFCHR | 0666, makedev(1, 7)) != 0)
    GTEST_SKIP() << "cannot make device nodes here (not root): " << std::strerror(errno);
  write_file_atomic(null, "discarded");
  EXPECT_EQ(kind_of(null), S_IFCHR);
  // /dev/full refuses every byte: an error, and the node is still the device.
  EXPECT_NE(write_error(full, "x").find("cannot write"), std::string::npos);
  EXPECT_EQ(kind_of(full), S_IFCHR);
  EXPECT_EQ(entries_in(dir), 2u);
}

TEST(AtomicFile, BlockDevicesAndSocketsAreRefused) {
  const std::string dir = testing::temp_dir("atomic_refused");
  const std::string block = dir + "/block", socket_path = dir + "/socket";
  if (::mknod(block.c_str(), S_IFBLK | 0600, makedev(7, 0)) == 0) {
    EXPECT_NE(write_error(block, "x").find("block device"), std::string::npos);
    EXPECT_EQ(kind_of(block), S_IFBLK);
  }
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  ASSERT_LT(socket_path.size(), sizeof address.sun_path);
  std::strcpy(address.sun_path, socket_path.c_str());
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  EXPECT_NE(write_error(socket_path, "x").find("socket"), std::string::npos);
  EXPECT_EQ(kind_of(socket_path), S_IFSOCK);
  ::close(fd);
}

TEST(AtomicFile, PipesAreWrittenInPlace) {
  const std::string dir = testing::temp_dir("atomic_fifo");
  const std::string fifo = dir + "/fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string received;
  std::thread reader([&] { received = slurp(fifo); });
  write_file_atomic(fifo, binary_bytes());
  reader.join();
  EXPECT_EQ(received, binary_bytes());
  EXPECT_EQ(kind_of(fifo), S_IFIFO);
}

// /dev/fd/N and /proc/self/fd/N name what the descriptor holds: a file opened for appending
// keeps what it had, and gets the bytes at its end, as a shell's >> would.
TEST(AtomicFile, StandardStreamNamesAreWrittenInPlace) {
  const std::string dir = testing::temp_dir("atomic_streams");
  const std::string log = dir + "/log.txt";
  std::ofstream(log) << "header\n";
  const int fd = ::open(log.c_str(), O_WRONLY | O_APPEND);
  ASSERT_GE(fd, 0);
  write_file_atomic("/proc/self/fd/" + std::to_string(fd), "first\n");
  write_file_atomic("/dev/fd/" + std::to_string(fd), "second\n");
  ::close(fd);
  EXPECT_EQ(slurp(log), "header\nfirst\nsecond\n");
  EXPECT_EQ(entries_in(dir), 1u);
}

TEST(AtomicFiles, ChangeTogether) {
  const std::string dir = testing::temp_dir("atomic_set");
  std::ofstream(dir + "/a.csv") << "old a";
  AtomicFiles files;
  files.add(dir + "/a.csv", "new a");
  files.add(dir + "/b.npy", "new b");
  EXPECT_EQ(slurp(dir + "/a.csv"), "old a");  // nothing replaced before commit
  files.commit();
  EXPECT_EQ(slurp(dir + "/a.csv"), "new a");
  EXPECT_EQ(slurp(dir + "/b.npy"), "new b");
  EXPECT_EQ(entries_in(dir), 2u);
}

// The case: the second output cannot be written, so the first, existing one must stay.
TEST(AtomicFiles, AFailedAddChangesNoFile) {
  const std::string dir = testing::temp_dir("atomic_set_fail");
  std::ofstream(dir + "/scaler.csv") << "precious";
  {
    AtomicFiles files;
    files.add(dir + "/scaler.csv", "replacement");
    EXPECT_THROW(files.add(dir + "/missing/features.npy", "x"), FileError);
  }  // destroyed uncommitted
  EXPECT_EQ(slurp(dir + "/scaler.csv"), "precious");
  EXPECT_EQ(entries_in(dir), 1u);  // the first file's temporary is gone too
}

TEST(AtomicFiles, AFailingDeviceIsWrittenBeforeAnyFileIsReplaced) {
  const std::string dir = testing::temp_dir("atomic_set_device");
  const std::string full = dir + "/full";
  if (::mknod(full.c_str(), S_IFCHR | 0666, makedev(1, 7)) != 0)
    GTEST_SKIP() << "cannot make device nodes here (not root): " << std::strerror(errno);
  std::ofstream(dir + "/scaler.csv") << "precious";
  AtomicFiles files;
  files.add(dir + "/scaler.csv", "replacement");
  files.add(full, "features");
  EXPECT_THROW(files.commit(), FileError);
  EXPECT_EQ(slurp(dir + "/scaler.csv"), "precious");
}

TEST(AtomicFile, ReadErrorsNameThePath) {
  const std::string dir = testing::temp_dir("atomic");
  const std::string missing = dir + "/missing.csv";
  try {
    read_file(missing);
    FAIL() << "expected FileError";
  } catch (const FileError& e) {
    EXPECT_EQ(std::string(e.what()), missing + ": cannot open: No such file or directory");
  }
  EXPECT_THROW(read_file(dir), FileError);  // a folder is not a file
}

TEST(AtomicFile, TheLongestFileNameIsWritable) {
  // 255 bytes is what Linux allows; the temporary name once added 12 to it and was refused.
  const std::string dir = testing::temp_dir("atomic");
  const std::string path = dir + "/" + std::string(255, 'n');
  write_file_atomic(path, "long");
  EXPECT_EQ(slurp(path), "long");
  write_file_atomic(path, "again");
  EXPECT_EQ(slurp(path), "again");
  EXPECT_EQ(entries_in(dir), 1u);
}

TEST(AtomicFile, TemporaryFilesOfKilledWritersAreRemovedByTheNextWrite) {
  const std::string dir = testing::temp_dir("atomic");
  // A process that has ended: its id is free (and not reused within this test in practice).
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_GT(child, 0);
  ASSERT_EQ(::waitpid(child, nullptr, 0), child);
  const std::string dead = dir + "/.out.csv.tmp-" + std::to_string(child) + "-a1B2c3";
  const std::string live = dir + "/.out.csv.tmp-" + std::to_string(::getppid()) + "-a1B2c3";
  const std::string other = dir + "/.out.csv.tmp-notes";  // not of the form: kept
  const std::string elsewhere = dir + "/.in.csv.tmp-" + std::to_string(child) + "-a1B2c3";
  for (const std::string& f : {dead, live, other, elsewhere}) std::ofstream(f) << "x";
  write_file_atomic(dir + "/out.csv", "new");
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(live));  // a writer that is still running
  EXPECT_TRUE(fs::exists(other));
  EXPECT_TRUE(fs::exists(elsewhere));  // another destination's: its own next write cleans it
  EXPECT_EQ(slurp(dir + "/out.csv"), "new");
}

TEST(FileErrorFormat, MessagesAreOnePrintableLine) {
  using namespace std::string_literals;
  EXPECT_EQ(printable("a\nb\r\n\tc"), "a b c");
  EXPECT_EQ(printable("nul\0here"s), "nul\\x00here");  // a NUL no longer cuts the message
  EXPECT_EQ(printable("\x01\x7f\xff\xc3"), "\\x01\\x7f\\xff\\xc3");
  EXPECT_EQ(printable("caf\xc3\xa9 \xe2\x82\xac"), "caf\xc3\xa9 \xe2\x82\xac");  // UTF-8 stays
  EXPECT_EQ(printable("\xc0\xaf\xed\xa0\x80"), "\\xc0\\xaf\\xed\\xa0\\x80");  // overlong, surrogate
  EXPECT_EQ(printable("abcdef", 3), "abc...");
  EXPECT_STREQ(FileError("bin\n.csv", "bad byte \x02"s + '\0', 1, 2).what(),
               "bin .csv:1:2: bad byte \\x02\\x00");
}

TEST(FileErrorFormat, PathLineColumn) {
  EXPECT_STREQ(FileError("a.csv", "bad", 3, 7).what(), "a.csv:3:7: bad");
  EXPECT_STREQ(FileError("a.csv", "bad", 3).what(), "a.csv:3: bad");
  EXPECT_STREQ(FileError("a.csv", "bad").what(), "a.csv: bad");
  const FileError e("m.sbm", "corrupt", 2, 5);
  EXPECT_EQ(e.path(), "m.sbm");
  EXPECT_EQ(e.line(), 2u);
  EXPECT_EQ(e.column(), 5u);
}

}  // namespace
}  // namespace smoothbeta
