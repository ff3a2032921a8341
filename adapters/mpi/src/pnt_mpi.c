/* SPDX-License-Identifier: Apache-2.0 */
/* The multi-process pass boundary: agree, max-reduce, sum, end the pass. */
#include <pnt/pnt_mpi.h>

#include "pnt_fail.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>

/* An MPI error as a pnt status (the communicator must return errors). */
static pnt_status mpi_fail(int code, const char *what) {
  char text[MPI_MAX_ERROR_STRING];
  int len = 0;
  if (MPI_Error_string(code, text, &len) != MPI_SUCCESS) len = 0;
  text[len] = '\0';
  return pnt_fail(PNT_ERROR_IO, "pnt_mpi_end_pass: %s failed: %s", what,
                       len ? text : "unknown MPI error");
}

/* Every rank learns whether any rank failed and whether the grids agree
 * (same cell count and pass count: max and max of the complement give the
 * largest and the smallest in one MAX reduction). */
static pnt_status agree(const pnt_grid *grid, pnt_status local, MPI_Comm comm) {
  int rank = 0;
  int rc = MPI_Comm_rank(comm, &rank);
  if (rc != MPI_SUCCESS) return mpi_fail(rc, "MPI_Comm_rank");
  const uint64_t passes = grid ? pnt_grid_pass_count(grid) : 0;
  const uint64_t cells = grid ? pnt_grid_cell_count(grid) : 0;
  uint64_t mine[6] = {(uint64_t)local, local != PNT_OK ? (uint64_t)rank + 1u : 0u,
                      passes, ~passes, cells, ~cells};
  uint64_t all[6];
  rc = MPI_Allreduce(mine, all, 6, MPI_UINT64_T, MPI_MAX, comm);
  if (rc != MPI_SUCCESS) return mpi_fail(rc, "MPI_Allreduce (agreement)");
  if (all[0] != PNT_OK) {
    if (local != PNT_OK) return local; /* keep this rank's own message */
    return pnt_fail((pnt_status)all[0],
                         "pnt_mpi_end_pass: rank %llu failed (%s); no rank changed anything",
                         (unsigned long long)(all[1] - 1u),
                         pnt_status_string((pnt_status)all[0]));
  }
  if (all[2] != ~all[3] || all[4] != ~all[5])
    return pnt_fail(PNT_ERROR_MISMATCH,
                         "pnt_mpi_end_pass: the ranks' grids differ (pass counts %llu..%llu, "
                         "cell counts %llu..%llu); start every rank from the same grid",
                         (unsigned long long)~all[3], (unsigned long long)all[2],
                         (unsigned long long)~all[5], (unsigned long long)all[4]);
  return PNT_OK;
}

/* Path lengths: every rank's pair, summed in rank order on every rank, so
 * all ranks hold the same bits whatever the reduction tree. */
static pnt_status sum_paths(const pnt_recorder_counts *local, MPI_Comm comm,
                            pnt_recorder_counts *merged) {
  int size = 0;
  int rc = MPI_Comm_size(comm, &size);
  if (rc != MPI_SUCCESS) return mpi_fail(rc, "MPI_Comm_size");
  double *pairs = (double *)malloc(2u * (size_t)size * sizeof *pairs);
  if (!pairs)
    return pnt_fail(PNT_ERROR_OUT_OF_MEMORY, "pnt_mpi_end_pass: cannot allocate %d ranks' path lengths", size);
  const double mine[2] = {local->path_length, local->initial_path_length};
  rc = MPI_Allgather(mine, 2, MPI_DOUBLE, pairs, 2, MPI_DOUBLE, comm);
  if (rc != MPI_SUCCESS) {
    free(pairs);
    return mpi_fail(rc, "MPI_Allgather (path lengths)");
  }
  merged->path_length = merged->initial_path_length = 0.0;
  for (int r = 0; r < size; ++r) {
    merged->path_length += pairs[2 * r];
    merged->initial_path_length += pairs[2 * r + 1];
  }
  free(pairs);
  return PNT_OK;
}

/* Every rank's counts summed (uint64) and path lengths summed in rank order
 * (the same double on every rank, for any K). counts NULL: none. */
static pnt_status reduce_counts(const pnt_recorder_counts *counts, MPI_Comm comm,
                                pnt_recorder_counts *merged) {
  pnt_recorder_counts zero;
  pnt_recorder_counts_init(&zero);
  pnt_recorder_counts_init(merged);
  if (!counts) counts = &zero;
  const uint64_t mine[4] = {counts->evaluations, counts->clamps, counts->invalid, counts->dropped};
  uint64_t sums[4];
  const int rc = MPI_Allreduce(mine, sums, 4, MPI_UINT64_T, MPI_SUM, comm);
  if (rc != MPI_SUCCESS) return mpi_fail(rc, "MPI_Allreduce (counts)");
  merged->evaluations = sums[0];
  merged->clamps = sums[1];
  merged->invalid = sums[2];
  merged->dropped = sums[3];
  return sum_paths(counts, comm, merged);
}

pnt_status pnt_mpi_end_pass_dense(pnt_grid *grid, float *max_density, uint64_t n_cells,
                                  const pnt_recorder_counts *counts, pnt_status local_status,
                                  MPI_Comm comm, pnt_pass_stats *stats) {
  pnt_status local = local_status;
  if (local == PNT_OK && (!grid || !max_density))
    local = pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "pnt_mpi_end_pass: NULL grid or array");
  if (local == PNT_OK && n_cells != pnt_grid_cell_count(grid))
    local = pnt_fail(PNT_ERROR_MISMATCH, "pnt_mpi_end_pass: %llu cells given, grid has %u",
                          (unsigned long long)n_cells, pnt_grid_cell_count(grid));
  pnt_status status = agree(local == PNT_OK ? grid : NULL, local, comm);
  if (status != PNT_OK) return status;

  int rc = MPI_Allreduce(MPI_IN_PLACE, max_density, (int)n_cells, MPI_FLOAT, MPI_MAX, comm);
  if (rc != MPI_SUCCESS) return mpi_fail(rc, "MPI_Allreduce (cell maxima)");
  pnt_recorder_counts merged;
  status = reduce_counts(counts, comm, &merged);
  if (status != PNT_OK) return status;
  /* Cannot fail here: grid, array and size were checked on every rank. */
  return pnt_grid_end_pass_dense(grid, max_density, n_cells, &merged, stats);
}

/* A learning grid's observations, reduced like the maxima: MAX of the seen
 * maxima (order-free), SUM of the uint64 counts; then the pass ends with
 * them (pnt_grid_end_pass_dense_observed), so every rank's grid equals the
 * one a single process learns from all the samples. */
static pnt_status end_pass_observed(pnt_grid *grid, float *max_density, float *seen_max,
                                    uint64_t *seen_count, uint64_t n_cells,
                                    const pnt_recorder_counts *counts, MPI_Comm comm,
                                    pnt_pass_stats *stats) {
  int rc = MPI_Allreduce(MPI_IN_PLACE, max_density, (int)n_cells, MPI_FLOAT, MPI_MAX, comm);
  if (rc != MPI_SUCCESS) return mpi_fail(rc, "MPI_Allreduce (cell maxima)");
  rc = MPI_Allreduce(MPI_IN_PLACE, seen_max, (int)n_cells, MPI_FLOAT, MPI_MAX, comm);
  if (rc != MPI_SUCCESS) return mpi_fail(rc, "MPI_Allreduce (observed maxima)");
  rc = MPI_Allreduce(MPI_IN_PLACE, seen_count, (int)n_cells, MPI_UINT64_T, MPI_SUM, comm);
  if (rc != MPI_SUCCESS) return mpi_fail(rc, "MPI_Allreduce (observation counts)");
  pnt_recorder_counts merged;
  const pnt_status status = reduce_counts(counts, comm, &merged);
  if (status != PNT_OK) return status;
  return pnt_grid_end_pass_dense_observed(grid, max_density, seen_max, seen_count, n_cells,
                                          &merged, stats);
}

static int grid_learns(const pnt_grid *grid) {
  pnt_learn_desc d;
  pnt_grid_get_learning(grid, &d);
  return (d.flags & PNT_LEARN_OBSERVE) != 0;
}

/* This rank's recorders as one dense array and summed counts. */
static pnt_status export_local(pnt_grid *grid, pnt_recorder *const *recorders, size_t n,
                               float **dense, pnt_recorder_counts *sum) {
  pnt_recorder_counts_init(sum);
  if (!grid) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "pnt_mpi_end_pass: grid is NULL");
  if (n > 0 && !recorders)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "pnt_mpi_end_pass: recorder array is NULL");
  for (size_t i = 0; i < n; ++i) {
    if (!recorders[i])
      return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "pnt_mpi_end_pass: recorder %zu is NULL", i);
    if (pnt_recorder_grid(recorders[i]) != grid)
      return pnt_fail(PNT_ERROR_MISMATCH, "pnt_mpi_end_pass: recorder %zu belongs to another grid", i);
    for (size_t j = 0; j < i; ++j)
      if (recorders[j] == recorders[i])
        return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                             "pnt_mpi_end_pass: recorder %zu is given twice (also at %zu)", i, j);
  }
  const uint32_t cells = pnt_grid_cell_count(grid);
  *dense = (float *)calloc(cells, sizeof **dense);
  if (!*dense)
    return pnt_fail(PNT_ERROR_OUT_OF_MEMORY, "pnt_mpi_end_pass: cannot allocate %u cells", cells);
  for (size_t i = 0; i < n; ++i) {
    pnt_recorder_counts c;
    (void)pnt_recorder_export_dense(recorders[i], *dense, cells); /* checked above */
    pnt_recorder_get_counts(recorders[i], &c);
    sum->evaluations += c.evaluations;
    sum->clamps += c.clamps;
    sum->invalid += c.invalid;
    sum->dropped += c.dropped;
    sum->path_length += c.path_length;
    sum->initial_path_length += c.initial_path_length;
  }
  return PNT_OK;
}

/* A grid with a learned control: its recorders' control statistics, dense
 * (lowest density, sum, count per cell) and, on a learning grid, its
 * observations. */
typedef struct control_arrays {
  float *seen_max;     /* learning grids only, else NULL */
  uint64_t *seen_count;
  float *seen_min;
  double *seen_sum;
  uint64_t *control_count;
} control_arrays;

static void free_control(control_arrays *a) {
  free(a->seen_max);
  free(a->seen_count);
  free(a->seen_min);
  free(a->seen_sum);
  free(a->control_count);
}

static pnt_status export_control(pnt_grid *grid, pnt_recorder *const *recorders, size_t n,
                                 uint64_t cells, control_arrays *a) {
  const size_t k = cells ? (size_t)cells : 1u;
  if (grid_learns(grid)) {
    a->seen_max = (float *)calloc(k, sizeof *a->seen_max);
    a->seen_count = (uint64_t *)calloc(k, sizeof *a->seen_count);
    if (!a->seen_max || !a->seen_count)
      return pnt_set_error(PNT_ERROR_OUT_OF_MEMORY, "pnt_mpi_end_pass: observations");
  }
  a->seen_min = (float *)malloc(k * sizeof *a->seen_min);
  a->seen_sum = (double *)calloc(k, sizeof *a->seen_sum);
  a->control_count = (uint64_t *)calloc(k, sizeof *a->control_count);
  if (!a->seen_min || !a->seen_sum || !a->control_count)
    return pnt_set_error(PNT_ERROR_OUT_OF_MEMORY, "pnt_mpi_end_pass: control statistics");
  for (uint64_t c = 0; c < cells; ++c) a->seen_min[c] = INFINITY;
  for (size_t i = 0; i < n; ++i) { /* recorders and size checked by export_local */
    if (a->seen_max)
      (void)pnt_recorder_export_observations(recorders[i], a->seen_max, a->seen_count, cells);
    (void)pnt_recorder_export_control(recorders[i], a->seen_min, a->seen_sum, a->control_count,
                                      cells);
  }
  return PNT_OK;
}

/* The control statistics reduced like the maxima: MIN of the lowest
 * densities, SUM of the counts (uint64, exact); the sums are added on rank
 * 0 and broadcast, so every rank ends the pass on the same bits (an
 * allreduce of doubles may round differently on different ranks). */
static pnt_status end_pass_control(pnt_grid *grid, float *max_density, control_arrays *a,
                                   uint64_t n_cells, const pnt_recorder_counts *counts,
                                   MPI_Comm comm, pnt_pass_stats *stats) {
  const int n = (int)n_cells;
  int rank = 0;
  int rc = MPI_Comm_rank(comm, &rank);
  if (rc != MPI_SUCCESS) return mpi_fail(rc, "MPI_Comm_rank");
  rc = MPI_Allreduce(MPI_IN_PLACE, max_density, n, MPI_FLOAT, MPI_MAX, comm);
  if (rc != MPI_SUCCESS) return mpi_fail(rc, "MPI_Allreduce (cell maxima)");
  if (a->seen_max) {
    rc = MPI_Allreduce(MPI_IN_PLACE, a->seen_max, n, MPI_FLOAT, MPI_MAX, comm);
    if (rc != MPI_SUCCESS) return mpi_fail(rc, "MPI_Allreduce (observed maxima)");
    rc = MPI_Allreduce(MPI_IN_PLACE, a->seen_count, n, MPI_UINT64_T, MPI_SUM, comm);
    if (rc != MPI_SUCCESS) return mpi_fail(rc, "MPI_Allreduce (observation counts)");
  }
  rc = MPI_Allreduce(MPI_IN_PLACE, a->seen_min, n, MPI_FLOAT, MPI_MIN, comm);
  if (rc != MPI_SUCCESS) return mpi_fail(rc, "MPI_Allreduce (lowest densities)");
  rc = MPI_Allreduce(MPI_IN_PLACE, a->control_count, n, MPI_UINT64_T, MPI_SUM, comm);
  if (rc != MPI_SUCCESS) return mpi_fail(rc, "MPI_Allreduce (control counts)");
  rc = MPI_Reduce(rank == 0 ? MPI_IN_PLACE : a->seen_sum, rank == 0 ? a->seen_sum : NULL, n,
                  MPI_DOUBLE, MPI_SUM, 0, comm);
  if (rc != MPI_SUCCESS) return mpi_fail(rc, "MPI_Reduce (density sums)");
  rc = MPI_Bcast(a->seen_sum, n, MPI_DOUBLE, 0, comm);
  if (rc != MPI_SUCCESS) return mpi_fail(rc, "MPI_Bcast (density sums)");
  pnt_recorder_counts merged;
  const pnt_status status = reduce_counts(counts, comm, &merged);
  if (status != PNT_OK) return status;
  return pnt_grid_end_pass_dense_control(grid, max_density, a->seen_max, a->seen_count,
                                         a->seen_min, a->seen_sum, a->control_count, n_cells,
                                         &merged, stats);
}

pnt_status pnt_mpi_end_pass(pnt_grid *grid, pnt_recorder *const *recorders, size_t n_recorders,
                            MPI_Comm comm, pnt_pass_stats *stats) {
  float *dense = NULL;
  pnt_recorder_counts sum;
  pnt_status local = export_local(grid, recorders, n_recorders, &dense, &sum);
  const uint64_t cells = local == PNT_OK ? pnt_grid_cell_count(grid) : 0;
  /* Every rank has the same grid (agree() checks it), so all take the same
   * branch; a learning grid also sends its observations, a grid with a
   * learned control its control statistics (the dense boundaries without
   * them refuse such a grid). */
  if (local == PNT_OK && pnt_grid_has_control(grid)) {
    control_arrays arrays = {NULL, NULL, NULL, NULL, NULL};
    local = export_control(grid, recorders, n_recorders, cells, &arrays);
    pnt_status status = agree(local == PNT_OK ? grid : NULL, local, comm);
    if (status == PNT_OK)
      status = end_pass_control(grid, dense, &arrays, cells, &sum, comm, stats);
    free_control(&arrays);
    free(dense);
    if (status == PNT_OK)
      for (size_t i = 0; i < n_recorders; ++i) pnt_recorder_reset(recorders[i]);
    return status;
  }
  if (local == PNT_OK && grid_learns(grid)) {
    float *seen_max = (float *)calloc(cells ? cells : 1, sizeof *seen_max);
    uint64_t *seen_count = (uint64_t *)calloc(cells ? cells : 1, sizeof *seen_count);
    if (!seen_max || !seen_count)
      local = pnt_fail(PNT_ERROR_OUT_OF_MEMORY, "pnt_mpi_end_pass: observations");
    for (size_t i = 0; local == PNT_OK && i < n_recorders; ++i)
      (void)pnt_recorder_export_observations(recorders[i], seen_max, seen_count, cells);
    pnt_status status = agree(local == PNT_OK ? grid : NULL, local, comm);
    if (status == PNT_OK)
      status = end_pass_observed(grid, dense, seen_max, seen_count, cells, &sum, comm, stats);
    free(seen_max);
    free(seen_count);
    free(dense);
    if (status == PNT_OK)
      for (size_t i = 0; i < n_recorders; ++i) pnt_recorder_reset(recorders[i]);
    return status;
  }
  const pnt_status status = pnt_mpi_end_pass_dense(grid, dense, cells, &sum, local, comm, stats);
  free(dense);
  if (status == PNT_OK)
    for (size_t i = 0; i < n_recorders; ++i) pnt_recorder_reset(recorders[i]);
  return status;
}
