/* SPDX-License-Identifier: Apache-2.0 */
/*
 * pnt_mpi.h — the pass boundary across processes (MPI), pnt::mpi.
 *
 * Several processes (MPI ranks, on one node or many) render the samples of
 * one pass on copies of the same grid. pnt_mpi_end_pass ends the pass on
 * every rank with the union of every rank's records:
 *   - the per-cell maxima: each rank exports its recorders densely
 *     (pnt_recorder_export_dense), one MPI_Allreduce with MPI_MAX merges
 *     them. max is exact and order-independent, so the merged array, and
 *     the grid every rank computes from it with pnt_grid_end_pass_dense,
 *     are bit-identical on every rank and for any number of ranks, and equal
 *     to the grid one process gets from all the recorders;
 *   - the integer counts (evaluations, clamps, invalid, dropped): summed
 *     exactly as uint64;
 *   - the indicator's path lengths (doubles): gathered from every rank and
 *     summed in rank order on every rank, so every rank gets the same bits.
 *     (A different number of ranks sums in another order: the lengths may
 *     differ in the last bits, as between thread counts in one process.)
 *   - on a grid with a learned control (pnt_grid_enable_control): each
 *     rank's control statistics (pnt_recorder_export_control): MIN of the
 *     lowest densities, SUM of the counts (uint64), the density sums added
 *     on rank 0 and broadcast (the same bits on every rank; another number
 *     of ranks may round the sums, so the controls, differently in the last
 *     bits, never the floors or majorants), then
 *     pnt_grid_end_pass_dense_control; a learning grid's observations go
 *     with them. Cost: one more allreduce of 4 and one of 8 bytes a cell,
 *     a reduce and a broadcast of 8 bytes a cell.
 * The statistics, and so every decision the schedule takes from them
 * (discovery rounds, warm-up), are the same on every rank.
 *
 * Cost per pass: one allreduce of cell_count floats (4 bytes a cell), two
 * of a few integers and one allgather of two doubles per rank.
 *
 * Collective: every rank of `comm` must call it, from one thread (the one
 * that ends passes; MPI_THREAD_FUNNELED is enough), with the same grid
 * (same descriptor, majorants and pass count: start every rank from the same
 * descriptor or file and end every pass with this call). Failure is
 * collective too: when any rank fails locally (bad argument, out of memory,
 * a grid of another size or pass count than the others'), EVERY rank returns
 * an error and nothing changes anywhere (grids and recorders as before), so
 * no rank is left waiting in a later collective. A failing MPI call returns
 * PNT_ERROR_IO with MPI's message; give `comm` the error handler
 * MPI_ERRORS_RETURN to get it (the default handler aborts the job).
 *
 * Errors: INVALID_ARGUMENT, MISMATCH, OUT_OF_MEMORY (on the rank where it
 * happened; the others return the same status with a message naming that
 * rank), IO (MPI).
 */
#ifndef PNT_MPI_H
#define PNT_MPI_H

#include <mpi.h>
#include <pnt/pnt.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Ends the pass on every rank of comm (see above); stats (may be NULL)
 * gets the merged statistics, the same on every rank. On success every
 * rank's recorders are reset. */
pnt_status pnt_mpi_end_pass(pnt_grid *grid, pnt_recorder *const *recorders,
                            size_t n_recorders, MPI_Comm comm,
                            pnt_pass_stats *stats);

/* The building block for callers that keep their own dense records (device
 * trackers, the Python bindings' export): merges `max_density` (cell_count
 * floats, changed in place to the element-wise max over ranks) and
 * `counts` (may be NULL: none) over comm and ends the pass with them.
 * `local_status` PNT_OK, or the status of a local failure, which makes every
 * rank fail as above. Collective like pnt_mpi_end_pass. A grid with a
 * learned control is refused (INVALID_ARGUMENT, on every rank): its
 * control statistics do not travel in these arrays; use pnt_mpi_end_pass. */
pnt_status pnt_mpi_end_pass_dense(pnt_grid *grid, float *max_density,
                                  uint64_t n_cells,
                                  const pnt_recorder_counts *counts,
                                  pnt_status local_status, MPI_Comm comm,
                                  pnt_pass_stats *stats);

#ifdef __cplusplus
}
#endif

#endif /* PNT_MPI_H */
