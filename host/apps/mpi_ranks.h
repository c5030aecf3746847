// tpde-cl under mpirun: the ranks that share one solve (tpde/ranks.h), over MPI when tpde-cl was
// built with it (TPDE_WITH_MPI) and launched by mpirun (its environment says so). Otherwise one
// process, as without MPI. Ranks other than 0 are silent (their stdout and stderr go to
// /dev/null) except for a failure of their own, which they print with their rank.
#pragma once
#include <memory>
#include <string>

#include <tpde/ranks.h>

namespace tpde::cli {

class RankSession {
 public:
  RankSession(int& argc, char**& argv);
  ~RankSession();  // leaves MPI
  RankSession(const RankSession&) = delete;
  RankSession& operator=(const RankSession&) = delete;
  // Launched by mpirun with several processes, but built without MPI: the message was printed.
  bool refused() const { return refused_; }
  int rank() const { return rank_; }
  int size() const { return size_; }
  Ranks* ranks();  // null for one process
  // After the checks before the solve (a collective): the status every rank exits with (0: go on).
  // Rank 0 prints its own failure's message, or else the first failing rank's, with its rank.
  int agree_on_start(int status, const std::string& message);
  // A failure during the shared solve: prints the message (with the rank) and ends every rank
  // with `status` (MPI_Abort); for one process, prints it and returns `status`.
  int fail(int status, const std::string& message);

 private:
  bool refused_ = false;
  int rank_ = 0, size_ = 1;
  int err_fd_ = 2;  // the stderr of this rank, kept where it was muted
  std::unique_ptr<Ranks> ranks_;
};

}  // namespace tpde::cli
