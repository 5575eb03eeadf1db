// The command line under mpirun (issue 14, item 4): smoothbeta-mpi runs fit, predict and
// session ask with their work split across the ranks (smoothbeta/parallel.hpp), each rank
// computing the same result; rank 0 alone writes the outputs, the session's store and prints.
#pragma once

#include <string>

namespace smoothbeta::cli {

// MPI_Init, the library's process group over MPI_COMM_WORLD, and, on ranks other than 0,
// the outputs of the command line (argv's --model of fit, --out of predict and session ask)
// redirected to a file of the rank's own that is removed at the end, and stdout and stderr to
// /dev/null. MPI_Finalize when it goes. Refuses (std::invalid_argument) a command other than
// fit, predict and session ask, and images (--image, --pixels): those run on one process.
class MpiRun {
 public:
  MpiRun(int& argc, char**& argv);  // MPI_Init and the process group
  ~MpiRun();
  MpiRun(const MpiRun&) = delete;
  MpiRun& operator=(const MpiRun&) = delete;
  // The checks and redirections above (throws std::invalid_argument or std::runtime_error).
  // Every rank sees the same command line and the same files, so every rank fails alike and
  // none is left waiting for another.
  void prepare(int argc, char** argv);
  int rank() const noexcept { return rank_; }
  // After a command failed with `message`: for session ask on several ranks, where the other
  // ranks would wait for this one forever (rank 0 holds the session's write lock for them),
  // ranks other than 0 say what failed on the standard error they started with, and the job
  // ends with MPI_Abort (rank 0's transaction is undone: nothing is reserved). Otherwise
  // returns: every rank of fit and predict fails alike.
  void after_error(const std::string& message, int status);

 private:
  int rank_ = 0, size_ = 1;
  bool abort_on_error_ = false;
  int saved_stderr_ = -1;
  std::string private_output_;
};

}  // namespace smoothbeta::cli
