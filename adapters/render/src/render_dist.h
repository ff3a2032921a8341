/* SPDX-License-Identifier: Apache-2.0 */
// render_dist.h — pnt-render over several processes (mpirun -np K).
//
// Each pass's rows are dealt to the ranks in blocks of Renderer::row_block()
// rows, round-robin: block b goes to rank b % K. A pixel's samples use the
// random stream (seed, pixel, pass, sample) on whichever rank renders it,
// and the SIMD batches are the same blocks as in one process, so every
// pixel's value does not depend on K. At every pass boundary the grid is
// merged over all ranks (pnt_mpi_end_pass: max of the cell maxima, so the
// same grid, bit for bit, on every rank and for every K). Rank 0 gathers
// the rows of the others before it writes images, checkpoints, the grid and
// statistics; it alone writes files.
//
// Failure: a rank that fails to start (scene, checkpoint) makes every rank
// exit 1 before the first pass; an MPI error (a rank died) aborts the whole
// job (MPI_Abort) with a message, never a hang. Without MPI in the build
// (render_mpi_stub.cpp) a launch under mpirun with K > 1 is refused.
#ifndef PNT_RENDER_DIST_H
#define PNT_RENDER_DIST_H

#include <pnt/pnt.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace pntr {

// What the renderer needs from the processes it shares a pass with.
class PassExchange {
 public:
  virtual ~PassExchange() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // Ends the pass with every rank's recorders (collective); the same grid
  // and statistics on every rank.
  // Errors: a pnt_status, the message in pnt_last_error_message().
  virtual pnt_status end_pass(pnt_grid *grid, pnt_recorder *const *recorders, size_t n,
                              pnt_pass_stats *stats) = 0;
  // Sums n counters over the ranks, in place (collective).
  virtual pnt_status sum(uint64_t *values, size_t n) = 0;
  // Rank 0 receives every rank's bytes in *all (all[r] from rank r, its
  // own included); the others only send (collective).
  virtual pnt_status gather(const std::vector<char> &mine,
                            std::vector<std::vector<char>> *all) = 0;
};

// The rows that rank `rank` of `size` renders: blocks of `block` rows,
// block b to rank b % size, in increasing order.
std::vector<int> rows_of_rank(int height, int block, int rank, int size);

// The processes of this run: one (rank 0 of 1, no exchange) unless started
// by mpirun.
class Cluster {
 public:
  ~Cluster();
  // Joins the MPI job when launched by mpirun (MPI_Init), else stays one
  // process. An error status (and message) when that fails or MPI is not
  // built in.
  pnt_status start(int *argc, char ***argv);
  int rank() const { return rank_; }
  int size() const { return size_; }
  bool root() const { return rank_ == 0; }
  PassExchange *exchange() { return exchange_.get(); }
  // The bitwise OR of every rank's flags (collective; the flags alone in
  // one process). An MPI failure aborts the job.
  unsigned agree(unsigned flags);
  // Whether every rank passes the same text (collective; true in one
  // process): the settings fingerprint, so that ranks started with other
  // scenes or settings stop before they mix their samples.
  bool same(const std::string &text);

 private:
  int rank_ = 0, size_ = 1;
  std::unique_ptr<PassExchange> exchange_;
  bool mpi_ = false;
};

}  // namespace pntr

#endif
