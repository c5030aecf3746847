// The ranks of tpde-cl under mpirun (mpi_ranks.h). The only file of the project that calls MPI:
// MPI_Init_thread (funneled: only the main thread calls MPI, TBB's workers never do), a broadcast
// of one number, and a gather written as point-to-point messages to rank 0 in rank order (the
// order of the additions on rank 0 is then fixed, and messages over 2 GiB go in pieces).
#include "apps/mpi_ranks.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#ifdef TPDE_WITH_MPI
// The C interface only: the C++ bindings of Open MPI and MPICH are deprecated and warn.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace tpde::cli {
namespace {

// The processes mpirun started (Open MPI, or a PMI launcher); 1 outside mpirun.
int launched_size() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"})
    if (const char* s = std::getenv(v)) return std::max(1, std::atoi(s));
  return 1;
}

// "tpde-cl: rank R: ..." for a message "tpde-cl: ..." of rank R > 0.
std::string with_rank(int rank, const std::string& m) {
  if (rank == 0) return m;
  return "tpde-cl: rank " + std::to_string(rank) + ": " + m.substr(m.rfind("tpde-cl: ", 0) == 0 ? 9 : 0);
}

void write_all(int fd, const std::string& s) {
  size_t at = 0;
  while (at < s.size()) {
    const ssize_t n = ::write(fd, s.data() + at, s.size() - at);
    if (n <= 0) return;
    at += size_t(n);
  }
}

#ifdef TPDE_WITH_MPI
constexpr size_t kPiece = size_t(1) << 30;

class MpiRanks final : public Ranks {
 public:
  MpiRanks(int rank, int size) : rank_(rank), size_(size) {}
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  uint64_t broadcast(uint64_t value) override {
    MPI_Bcast(&value, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
    return value;
  }
  void gather(const std::vector<unsigned char>& mine, const Take& take) override {
    if (rank_ != 0) {
      uint64_t n = mine.size();
      MPI_Send(&n, 1, MPI_UINT64_T, 0, 0, MPI_COMM_WORLD);
      for (size_t at = 0; at < mine.size(); at += kPiece)
        MPI_Send(mine.data() + at, int(std::min(kPiece, mine.size() - at)), MPI_BYTE, 0, 1, MPI_COMM_WORLD);
      return;
    }
    take(0, mine);
    std::vector<unsigned char> theirs;
    for (int r = 1; r < size_; ++r) {
      uint64_t n = 0;
      MPI_Recv(&n, 1, MPI_UINT64_T, r, 0, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      theirs.resize(n);
      for (size_t at = 0; at < n; at += kPiece)
        MPI_Recv(theirs.data() + at, int(std::min<size_t>(kPiece, n - at)), MPI_BYTE, r, 1, MPI_COMM_WORLD,
                 MPI_STATUS_IGNORE);
      take(r, theirs);
    }
  }

 private:
  int rank_, size_;
};
#endif

}  // namespace

RankSession::RankSession(int& argc, char**& argv) {
  if (launched_size() <= 1) return;
#ifdef TPDE_WITH_MPI
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  ranks_ = std::make_unique<MpiRanks>(rank_, size_);
  if (rank_ != 0) {
    err_fd_ = ::dup(2);
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) ::dup2(null, 1), ::dup2(null, 2), ::close(null);
  }
#else
  (void)argc, (void)argv;
  refused_ = true;
  // Every process would solve the whole scene and write the same files: refuse, on the first only.
  const char* r = std::getenv("OMPI_COMM_WORLD_RANK");
  if (!r || std::atoi(r) == 0)
    write_all(2, "tpde-cl: started by mpirun with " + std::to_string(launched_size()) +
                     " processes, but built without MPI (install libopenmpi-dev and rebuild)\n");
#endif
}

RankSession::~RankSession() {
#ifdef TPDE_WITH_MPI
  if (ranks_) MPI_Finalize();
#endif
}

Ranks* RankSession::ranks() { return ranks_.get(); }

int RankSession::agree_on_start(int status, const std::string& message) {
  if (!ranks_) {
    if (status) write_all(2, message);
    return status;
  }
  // The status, then the message.
  std::vector<unsigned char> mine(sizeof(int) + message.size());
  std::memcpy(mine.data(), &status, sizeof(int));
  std::memcpy(mine.data() + sizeof(int), message.data(), message.size());
  uint64_t agreed = 0;
  ranks_->gather(mine, [&](int r, const std::vector<unsigned char>& b) {
    int s = 0;
    std::memcpy(&s, b.data(), sizeof(int));
    if (!s || agreed) return;
    write_all(2, with_rank(r, std::string(b.begin() + sizeof(int), b.end())));
    agreed = uint64_t(s);
  });
  return int(ranks_->broadcast(agreed));
}

int RankSession::fail(int status, const std::string& message) {
  if (!ranks_) return write_all(2, message), status;
  write_all(err_fd_, with_rank(rank_, message));
#ifdef TPDE_WITH_MPI
  MPI_Abort(MPI_COMM_WORLD, status);
#endif
  return status;
}

}  // namespace tpde::cli
