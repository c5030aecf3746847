// How one solve is shared by several processes (MPI ranks; tpde-cl's implementation is
// host/apps/mpi_ranks.cpp): the communication a solve needs, and nothing about MPI itself. With
// K ranks every rank loads the same scene and calls solve() with the same options; the run has
// max(passes, K) passes, rank r traces and estimates passes r, r + K, r + 2K, ... (the photons of
// those passes, so the same seed traces the same photons however the run is split), and rank 0
// adds every pass's sums in pass order: its solution is that of the single-process run with that
// many passes, bit for bit. Sums meet on rank 0 after every K passes, so a rank keeps one pass's
// sums at a time. The other ranks' solutions hold only their own passes.
#pragma once
#include <cstdint>
#include <functional>
#include <vector>

namespace tpde {

class Ranks {
 public:
  virtual ~Ranks() = default;
  virtual int rank() const = 0;  // 0 .. size() - 1
  virtual int size() const = 0;
  // Rank 0's value, on every rank (a collective: every rank calls it in the same order).
  virtual uint64_t broadcast(uint64_t value) = 0;
  // Every rank's bytes to rank 0, handed to `take` there one rank at a time in rank order (its
  // own first), so that rank 0 holds one message at a time; the others only send (a collective).
  using Take = std::function<void(int rank, const std::vector<unsigned char>& bytes)>;
  virtual void gather(const std::vector<unsigned char>& mine, const Take& take) = 0;
};

}  // namespace tpde
