#include "mpi_group.hpp"

#include <mpi.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

#include "smoothbeta/parallel.hpp"

namespace smoothbeta::cli {
namespace {

// MPI counts are ints: longer messages go in pieces.
constexpr std::size_t kPiece = static_cast<std::size_t>(std::numeric_limits<int>::max() / 2);

class MpiGroup : public ProcessGroup {
 public:
  MpiGroup() {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void send(int to, const double* values, std::size_t count) override {
    for (std::size_t at = 0; at < count; at += kPiece)
      MPI_Send(values + at, static_cast<int>(std::min(kPiece, count - at)), MPI_DOUBLE, to, 0,
               MPI_COMM_WORLD);
  }
  void receive(int from, double* values, std::size_t count) override {
    for (std::size_t at = 0; at < count; at += kPiece)
      MPI_Recv(values + at, static_cast<int>(std::min(kPiece, count - at)), MPI_DOUBLE, from, 0,
               MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  }
  void broadcast(int root, double* values, std::size_t count) override {
    for (std::size_t at = 0; at < count; at += kPiece)
      MPI_Bcast(values + at, static_cast<int>(std::min(kPiece, count - at)), MPI_DOUBLE, root,
                MPI_COMM_WORLD);
  }

 private:
  int rank_ = 0, size_ = 1;
};

// argv[i + 1] after `option`, or the value of `option=...` in argv[i]; -1 if absent.
int option_index(int argc, char** argv, const char* option, bool& joined) {
  const std::size_t length = std::strlen(option);
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], option) == 0 && i + 1 < argc) {
      joined = false;
      return i + 1;
    }
    if (std::strncmp(argv[i], option, length) == 0 && argv[i][length] == '=') {
      joined = true;
      return i;
    }
  }
  return -1;
}

}  // namespace

MpiRun::MpiRun(int& argc, char**& argv) {
  MPI_Init(&argc, &argv);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  set_process_group(std::make_shared<MpiGroup>());
}

void MpiRun::prepare(int argc, char** argv) {
  const std::string command = argc > 1 ? argv[1] : "";
  for (int i = 1; i < argc; ++i)
    for (const char* image : {"--image", "--pixels"})
      if (std::strncmp(argv[i], image, std::strlen(image)) == 0)
        throw std::invalid_argument(std::string(image) +
                                    " runs on one process: start it without mpirun");
  const bool session = command == "session";
  const std::string verb = session && argc > 2 ? argv[2] : "";
  if (session && verb != "ask" && verb != "--help" && verb != "-h")
    throw std::invalid_argument(
        "under mpirun only fit, predict and session ask run, split "
        "across the ranks; run 'session " +
        verb + "' without mpirun");
  if (!session && command != "fit" && command != "predict" && command != "--version" &&
      command != "--help" && command != "-h")
    throw std::invalid_argument(
        "under mpirun only fit, predict and session ask run, split "
        "across the ranks; run '" +
        command + "' without mpirun");
  abort_on_error_ = session && size_ > 1;
  if (rank_ == 0) return;
  // Ranks other than 0 compute the same result and keep it to themselves.
  bool joined = false;
  const int at = option_index(argc, argv, command == "fit" ? "--model" : "--out", joined);
  if (at >= 0) {
    char name[] = "/tmp/smoothbeta-mpi-rankXXXXXX";
    const int fd = ::mkstemp(name);
    if (fd < 0)
      throw std::runtime_error("cannot create a scratch file in /tmp for rank " +
                               std::to_string(rank_));
    ::close(fd);
    private_output_ = name;
    static std::string replaced;  // argv keeps pointing at it
    replaced = joined ? std::string(command == "fit" ? "--model=" : "--out=") + name : name;
    argv[at] = replaced.data();
  }
  if (abort_on_error_) saved_stderr_ = ::dup(STDERR_FILENO);
  if (std::freopen("/dev/null", "w", stdout) == nullptr ||
      std::freopen("/dev/null", "w", stderr) == nullptr)
    throw std::runtime_error("cannot silence rank " + std::to_string(rank_));
}

void MpiRun::after_error(const std::string& message, int status) {
  if (!abort_on_error_) return;
  if (rank_ > 0 && saved_stderr_ >= 0) {
    const std::string line =
        "smoothbeta: error (rank " + std::to_string(rank_) + "): " + message + "\n";
    [[maybe_unused]] const ssize_t written = ::write(saved_stderr_, line.data(), line.size());
  }
  std::fflush(nullptr);
  MPI_Abort(MPI_COMM_WORLD, status);
}

MpiRun::~MpiRun() {
  set_process_group(nullptr);
  if (!private_output_.empty()) std::remove(private_output_.c_str());
  MPI_Finalize();
}

}  // namespace smoothbeta::cli
