// SPDX-License-Identifier: Apache-2.0
// render_mpi.cpp — pnt-render's processes over MPI (render_dist.h): the
// pass boundary through pnt_mpi_end_pass, counters and film rows to rank 0.
#include "render_dist.h"

#include <pnt/pnt_mpi.h>

#include "pnt_fail.h"

#include <climits>
#include <cstdio>
#include <cstdlib>

namespace pntr {

namespace {

// A failed MPI call means a rank died or the job is broken: no rank may go
// on (the others would wait for it forever), so the whole job stops.
[[noreturn]] void abort_job(int rank, const std::string &what) {
  std::fprintf(stderr, "pnt-render: rank %d: %s: stopping every rank\n", rank, what.c_str());
  std::fflush(stderr);
  MPI_Abort(MPI_COMM_WORLD, 1);
  std::exit(1);  // not reached: MPI_Abort does not return
}

std::string mpi_message(int code) {
  char text[MPI_MAX_ERROR_STRING];
  int len = 0;
  if (MPI_Error_string(code, text, &len) != MPI_SUCCESS) return "unknown MPI error";
  return std::string(text, size_t(len));
}

class MpiExchange : public PassExchange {
 public:
  MpiExchange(MPI_Comm comm, int rank, int size) : comm_(comm), rank_(rank), size_(size) {}
  ~MpiExchange() override { MPI_Comm_free(&comm_); }
  int rank() const override { return rank_; }
  int size() const override { return size_; }

  pnt_status end_pass(pnt_grid *grid, pnt_recorder *const *recorders, size_t n,
                      pnt_pass_stats *stats) override {
    const pnt_status s = pnt_mpi_end_pass(grid, recorders, n, comm_, stats);
    if (s == PNT_ERROR_IO) abort_job(rank_, pnt_last_error_message());
    if (s != PNT_OK) return pnt_fail(s, "end of pass: %s", pnt_last_error_message());
    return PNT_OK;
  }

  pnt_status sum(uint64_t *values, size_t n) override {
    check(MPI_Allreduce(MPI_IN_PLACE, values, int(n), MPI_UINT64_T, MPI_SUM, comm_), "MPI_Allreduce");
    return PNT_OK;
  }

  pnt_status gather(const std::vector<char> &mine, std::vector<std::vector<char>> *all) override {
    uint64_t bytes = mine.size();
    std::vector<uint64_t> sizes(size_t(size_), 0);
    check(MPI_Gather(&bytes, 1, MPI_UINT64_T, sizes.data(), 1, MPI_UINT64_T, 0, comm_), "MPI_Gather");
    // every rank learns whether the film fits one message per rank
    uint64_t largest = bytes;
    check(MPI_Allreduce(MPI_IN_PLACE, &largest, 1, MPI_UINT64_T, MPI_MAX, comm_), "MPI_Allreduce");
    if (largest > uint64_t(INT_MAX))
      return pnt_fail(PNT_ERROR_TOO_LARGE,
                      "film share of %llu MiB per rank is too large to gather; use more ranks "
                      "or a smaller image", (unsigned long long)(largest >> 20));
    std::vector<int> counts(size_t(size_), 0), displs(size_t(size_), 0);
    std::vector<char> recv;
    if (rank_ == 0) {
      uint64_t total = 0;
      for (int r = 0; r < size_; ++r) {
        counts[size_t(r)] = int(sizes[size_t(r)]);
        displs[size_t(r)] = int(total);
        total += sizes[size_t(r)];
      }
      if (total > uint64_t(INT_MAX)) abort_job(rank_, "film too large to gather on rank 0");
      recv.resize(size_t(total));
    }
    check(MPI_Gatherv(mine.data(), int(bytes), MPI_BYTE, recv.data(), counts.data(), displs.data(),
                      MPI_BYTE, 0, comm_),
          "MPI_Gatherv");
    if (rank_ == 0) {
      all->assign(size_t(size_), {});
      for (int r = 0; r < size_; ++r)
        (*all)[size_t(r)].assign(recv.begin() + displs[size_t(r)],
                                 recv.begin() + displs[size_t(r)] + counts[size_t(r)]);
    }
    return PNT_OK;
  }

  // Whether every rank has the same value: the largest value and the
  // largest complement (= the smallest) agree.
  bool equal(uint64_t value) {
    uint64_t v[2] = {value, ~value};
    check(MPI_Allreduce(MPI_IN_PLACE, v, 2, MPI_UINT64_T, MPI_MAX, comm_), "MPI_Allreduce");
    return v[0] == ~v[1];
  }

  unsigned agree(unsigned flags) {
    check(MPI_Allreduce(MPI_IN_PLACE, &flags, 1, MPI_UNSIGNED, MPI_BOR, comm_), "MPI_Allreduce");
    return flags;
  }

 private:
  void check(int code, const char *what) const {
    if (code != MPI_SUCCESS) abort_job(rank_, std::string("MPI: ") + what + ": " + mpi_message(code));
  }
  MPI_Comm comm_;
  int rank_, size_;
};

bool launched_by_mpirun() {
  for (const char *var : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(var)) return true;
  return false;
}

}  // namespace

Cluster::~Cluster() {
  exchange_.reset();  // frees its communicator before MPI_Finalize
  if (mpi_) MPI_Finalize();
}

pnt_status Cluster::start(int *argc, char ***argv) {
  if (!launched_by_mpirun()) return PNT_OK;
  int provided = 0;
  // Only the thread that ends passes calls MPI; the workers never do.
  if (MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
    return pnt_fail(PNT_ERROR_IO, "MPI_Init_thread failed");
  mpi_ = true;
  MPI_Comm comm;
  if (MPI_Comm_dup(MPI_COMM_WORLD, &comm) != MPI_SUCCESS ||
      MPI_Comm_set_errhandler(comm, MPI_ERRORS_RETURN) != MPI_SUCCESS ||
      MPI_Comm_rank(comm, &rank_) != MPI_SUCCESS || MPI_Comm_size(comm, &size_) != MPI_SUCCESS)
    return pnt_fail(PNT_ERROR_IO, "cannot set up the MPI communicator");
  exchange_.reset(new MpiExchange(comm, rank_, size_));
  return PNT_OK;
}

bool Cluster::same(const std::string &text) {
  if (!exchange_) return true;
  uint64_t h = 1469598103934665603ull;  // FNV-1a
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  return static_cast<MpiExchange *>(exchange_.get())->equal(h);
}

unsigned Cluster::agree(unsigned flags) {
  return exchange_ ? static_cast<MpiExchange *>(exchange_.get())->agree(flags) : flags;
}

}  // namespace pntr
