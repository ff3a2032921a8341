/* SPDX-License-Identifier: Apache-2.0 */
/* pnt_mpi_end_pass under mpirun -np K (CTest runs K = 1..4):
 *  - every rank holds the same grid after every pass, bit for bit;
 *  - it equals the grid ONE process learns from the same samples with
 *    pnt_grid_end_pass (so it is the same for every K), with the same
 *    statistics (path lengths to rounding: another summation order);
 *  - a local failure on one rank (a recorder of another grid, a grid with
 *    another pass count) makes every rank fail, changes nothing, and the
 *    next pass works: no rank hangs;
 *  - all of it again on grids with a learned control (pnt_grid_enable_control,
 *    samples through pnt_clamp_residual): majorants and floors bit for bit,
 *    controls the same bits on every rank and equal to one process's up to
 *    the rounding of the summed densities.
 * Prints "mpi_end_pass: K ranks ok" on rank 0 and exits 0, else non-zero. */
#include <pnt/pnt_mpi.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define RES 12u
#define PASSES 6
#define SAMPLES 20000u
#define RECORDERS 3

static int g_failures = 0;
static int g_rank = 0;
#define CHECK(cond, ...)                                                   \
  do {                                                                     \
    if (!(cond)) {                                                         \
      fprintf(stderr, "rank %d: %s:%d: %s: ", g_rank, __FILE__, __LINE__, #cond); \
      fprintf(stderr, __VA_ARGS__);                                        \
      fputc('\n', stderr);                                                 \
      g_failures++;                                                        \
    }                                                                      \
  } while (0)

static uint64_t splitmix(uint64_t *s) {
  uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
static double uniform(uint64_t *s) { return (double)(splitmix(s) >> 11) * 0x1p-53; }

/* Sample k of pass p: a cell and a density, the same on every rank. A dense
 * blob with a few outliers, so passes keep raising cells. */
static void sample(uint32_t pass, uint32_t k, uint32_t *cell, float *density, double *path) {
  uint64_t s = ((uint64_t)pass << 32) ^ k ^ 0x5EEDull;
  splitmix(&s);
  const uint32_t x = (uint32_t)(splitmix(&s) % RES), y = (uint32_t)(splitmix(&s) % RES),
                 z = (uint32_t)(splitmix(&s) % RES);
  *cell = x + RES * (y + RES * z);
  const double r2 = ((double)x - 6) * (x - 6.0) + (y - 5.0) * (y - 5.0) + (z - 6.0) * (z - 6.0);
  *density = (float)(8.0 * exp(-r2 / 9.0) * uniform(&s) + (uniform(&s) < 0.001 ? 40.0 : 0.0));
  *path = 0.01 + uniform(&s);
}

/* The clamp a tracker would make (a residual tracker's on a grid with a
 * control), plus the indicator's path. */
static void feed(const pnt_grid *g, pnt_recorder *rec, uint32_t pass, uint32_t k) {
  uint32_t cell;
  float density;
  double path;
  sample(pass, k, &cell, &density, &path);
  if (pnt_grid_has_control(g))
    (void)pnt_clamp_residual(rec, cell, density);
  else
    (void)pnt_clamp(rec, cell, density);
  const int initial = pnt_grid_majorant(g, cell) == pnt_grid_initial_majorant(g);
  pnt_recorder_add_path(rec, path, initial ? path : 0.0);
}

static pnt_grid *new_grid(int control) {
  pnt_grid_desc d;
  const float lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
  pnt_grid_desc_init_box(&d, lo, hi, RES);
  d.delta_relative = 0.05f;
  pnt_grid *g = NULL;
  if (pnt_grid_create(&d, &g) != PNT_OK) return NULL;
  if (control && pnt_grid_enable_control(g) != PNT_OK) {
    pnt_grid_destroy(g);
    return NULL;
  }
  return g;
}

/* Every rank's array (majorants, floors, controls) equals rank 0's, bit
 * for bit. */
static void check_array_on_every_rank(const float *values, uint32_t cells, MPI_Comm comm,
                                      int pass, const char *what) {
  float *root = (float *)malloc(cells * sizeof *root);
  memcpy(root, values, cells * sizeof *root);
  MPI_Bcast(root, (int)cells, MPI_FLOAT, 0, comm);
  CHECK(memcmp(root, values, cells * sizeof *root) == 0, "pass %d: %s differ from rank 0's",
        pass, what);
  free(root);
}

static void check_same_on_every_rank(const pnt_grid *g, MPI_Comm comm, int pass) {
  const uint32_t cells = pnt_grid_cell_count(g);
  check_array_on_every_rank(pnt_grid_majorants(g), cells, comm, pass, "majorants");
  if (!pnt_grid_has_control(g)) return;
  check_array_on_every_rank(pnt_grid_floors(g), cells, comm, pass, "floors");
  check_array_on_every_rank(pnt_grid_controls(g), cells, comm, pass, "controls");
}

/* A grid with a control: the floors as one process learns them, bit for
 * bit; the controls (means of the evaluated densities) to the rounding of
 * the summed doubles. */
static void check_control_as_one_process(const pnt_grid *g, const pnt_grid *ref, uint32_t pass) {
  if (!pnt_grid_has_control(g)) return;
  const uint32_t cells = pnt_grid_cell_count(g);
  CHECK(memcmp(pnt_grid_floors(g), pnt_grid_floors(ref), cells * 4) == 0,
        "pass %u: merged floors differ from the one-process floors", pass);
  int positive = 0;
  for (uint32_t c = 0; c < cells; ++c) {
    const float a = pnt_grid_controls(g)[c], b = pnt_grid_controls(ref)[c];
    CHECK(fabsf(a - b) <= 1e-6f * b, "pass %u cell %u: control %.9g vs %.9g", pass, c, a, b);
    positive += b > 0.0f;
  }
  CHECK(pass == 0 || positive > 0, "pass %u: no cell has a control", pass);
}

static void run(MPI_Comm comm, int size, int control) {
  pnt_grid *grid = new_grid(control), *reference = new_grid(control), *other = new_grid(control);
  pnt_recorder *recs[RECORDERS] = {NULL}, *ref = NULL, *foreign = NULL;
  CHECK(grid && reference && other, "grid creation (control %d)", control);
  if (!(grid && reference && other)) return;
  for (int i = 0; i < RECORDERS; ++i) pnt_recorder_create(grid, &recs[i]);
  pnt_recorder_create(reference, &ref);
  pnt_recorder_create(other, &foreign);

  for (uint32_t pass = 0; pass < PASSES; ++pass) {
    /* this rank's share: sample k on rank k % size, spread over recorders */
    for (uint32_t k = (uint32_t)g_rank; k < SAMPLES; k += (uint32_t)size)
      feed(grid, recs[(k / (uint32_t)size) % RECORDERS], pass, k);
    for (uint32_t k = 0; k < SAMPLES; ++k) feed(reference, ref, pass, k);

    if (pass == 2) {
      /* rank size-1 passes a recorder of another grid: all fail, none hangs */
      pnt_recorder *bad[RECORDERS + 1] = {recs[0], recs[1], recs[2], foreign};
      const int culprit = g_rank == size - 1;
      pnt_pass_stats st;
      const pnt_status s = pnt_mpi_end_pass(grid, bad, culprit ? RECORDERS + 1 : RECORDERS, comm, &st);
      CHECK(s == PNT_ERROR_MISMATCH, "failure on one rank: status %d", (int)s);
      CHECK(culprit || strstr(pnt_last_error_message(), "rank") != NULL, "message: %s",
            pnt_last_error_message());
      CHECK(pnt_grid_pass_count(grid) == pass, "failed call changed the pass count");
      CHECK(pnt_recorder_exceeded_cells(recs[0]) > 0 || SAMPLES / (unsigned)size < 100,
            "failed call reset the recorders");
    }

    pnt_pass_stats st, rs;
    const pnt_status s = pnt_mpi_end_pass(grid, recs, RECORDERS, comm, &st);
    CHECK(s == PNT_OK, "pass %u: %s", pass, pnt_last_error_message());
    pnt_recorder *one[1] = {ref};
    CHECK(pnt_grid_end_pass(reference, one, 1, &rs) == PNT_OK, "reference pass");
    const uint32_t cells = pnt_grid_cell_count(grid);
    CHECK(memcmp(pnt_grid_majorants(grid), pnt_grid_majorants(reference), cells * 4) == 0,
          "pass %u: merged grid differs from the one-process grid", pass);
    CHECK(st.evaluations == rs.evaluations && st.clamps == rs.clamps && st.invalid == rs.invalid,
          "pass %u: counts %llu/%llu vs %llu/%llu", pass, (unsigned long long)st.evaluations,
          (unsigned long long)st.clamps, (unsigned long long)rs.evaluations,
          (unsigned long long)rs.clamps);
    CHECK(st.cells_exceeded == rs.cells_exceeded && st.cells_raised == rs.cells_raised &&
              st.max_excess == rs.max_excess && st.max_excess_cell == rs.max_excess_cell,
          "pass %u: cell statistics differ", pass);
    CHECK(fabs(st.path_length - rs.path_length) <= 1e-12 * rs.path_length &&
              fabs(st.initial_path_length - rs.initial_path_length) <= 1e-12 * rs.path_length,
          "pass %u: path %.17g vs %.17g", pass, st.path_length, rs.path_length);
    CHECK(pass == 0 || st.cells_raised > 0 || pass > 3, "pass %u raised nothing", pass);
    /* the same statistics bits on every rank (the schedule decides on them) */
    double mine[2] = {st.path_length, st.initial_path_fraction}, r0[2];
    memcpy(r0, mine, sizeof r0);
    MPI_Bcast(r0, 2, MPI_DOUBLE, 0, comm);
    CHECK(memcmp(r0, mine, sizeof r0) == 0, "pass %u: statistics differ from rank 0's", pass);
    check_same_on_every_rank(grid, comm, (int)pass);
    check_control_as_one_process(grid, reference, pass);
  }

  /* a rank whose grid has another pass count: every rank refuses */
  if (g_rank == 0) {
    CHECK(pnt_grid_end_pass(other, NULL, 0, NULL) == PNT_OK, "other grid");
  }
  pnt_grid *mine = g_rank == 0 ? other : grid;
  const uint64_t before = pnt_grid_pass_count(mine);
  const pnt_status s = pnt_mpi_end_pass(mine, NULL, 0, comm, NULL);
  CHECK(size == 1 || s == PNT_ERROR_MISMATCH, "grids of different pass counts: status %d", (int)s);
  CHECK(size == 1 || pnt_grid_pass_count(mine) == before, "refused call changed the grid");

  for (int i = 0; i < RECORDERS; ++i) pnt_recorder_destroy(recs[i]);
  pnt_recorder_destroy(ref);
  pnt_recorder_destroy(foreign);
  pnt_grid_destroy(grid);
  pnt_grid_destroy(reference);
  pnt_grid_destroy(other);
}

int main(int argc, char **argv) {
  MPI_Init(&argc, &argv);
  MPI_Comm comm;
  MPI_Comm_dup(MPI_COMM_WORLD, &comm);
  MPI_Comm_set_errhandler(comm, MPI_ERRORS_RETURN);
  int size = 1;
  MPI_Comm_rank(comm, &g_rank);
  MPI_Comm_size(comm, &size);
  run(comm, size, 0);
  run(comm, size, 1);
  int failures = g_failures, total = 0;
  MPI_Allreduce(&failures, &total, 1, MPI_INT, MPI_SUM, comm);
  if (g_rank == 0) printf("mpi_end_pass: %d ranks %s (%d failed checks)\n", size, total ? "FAILED" : "ok", total);
  MPI_Comm_free(&comm);
  MPI_Finalize();
  return total ? 1 : 0;
}
