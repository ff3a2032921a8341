/* SPDX-License-Identifier: Apache-2.0 */
/* Prints the binary layout of pnt's public types, one fact per line, for the
 * ABI check (abi_check.py compares it with pnt-abi-<N>.txt):
 *   struct <name> size <bytes> align <bytes>
 *   field <struct>.<member> offset <bytes> size <bytes>
 *   enum <NAME> <value>
 * A new public struct or member must be added here (and then recorded). */
#include <pnt/pnt.h>

#include <stdalign.h>
#include <stddef.h>
#include <stdio.h>

#define STRUCT(T) \
  printf("struct %s size %zu align %zu\n", #T, sizeof(T), alignof(T))
#define FIELD(T, m)                                                  \
  printf("field %s.%s offset %zu size %zu\n", #T, #m, offsetof(T, m), \
         sizeof(((T *)0)->m))
#define ENUM(v) printf("enum %s %lld\n", #v, (long long)(v))

int main(void) {
  printf("abi_version %d\n", PNT_ABI_VERSION);

  STRUCT(pnt_grid_desc);
  FIELD(pnt_grid_desc, box_min);
  FIELD(pnt_grid_desc, box_max);
  FIELD(pnt_grid_desc, resolution);
  FIELD(pnt_grid_desc, initial_majorant);
  FIELD(pnt_grid_desc, delta_absolute);
  FIELD(pnt_grid_desc, delta_relative);
  FIELD(pnt_grid_desc, max_majorant);

  STRUCT(pnt_grid_summary);
  FIELD(pnt_grid_summary, min_majorant);
  FIELD(pnt_grid_summary, max_majorant);
  FIELD(pnt_grid_summary, mean_majorant);
  FIELD(pnt_grid_summary, majorant_integral);
  STRUCT(pnt_learn_desc);
  FIELD(pnt_learn_desc, flags);
  FIELD(pnt_learn_desc, tighten_evaluations);
  FIELD(pnt_learn_desc, inherit_scale);
  STRUCT(pnt_grid_learning_stats);
  FIELD(pnt_grid_learning_stats, observed);
  FIELD(pnt_grid_learning_stats, inherited);
  FIELD(pnt_grid_learning_stats, exact);

  STRUCT(pnt_segment);
  FIELD(pnt_segment, t0);
  FIELD(pnt_segment, t1);
  FIELD(pnt_segment, majorant);
  FIELD(pnt_segment, cell);

  /* Caller-allocated: its size is ABI even though its contents are not. */
  STRUCT(pnt_segment_iterator);
  STRUCT(pnt_segment_walk_);

  STRUCT(pnt_recorder_counts);
  FIELD(pnt_recorder_counts, evaluations);
  FIELD(pnt_recorder_counts, clamps);
  FIELD(pnt_recorder_counts, invalid);
  FIELD(pnt_recorder_counts, dropped);
  FIELD(pnt_recorder_counts, path_length);
  FIELD(pnt_recorder_counts, initial_path_length);

  STRUCT(pnt_pass_stats);
  FIELD(pnt_pass_stats, pass_index);
  FIELD(pnt_pass_stats, evaluations);
  FIELD(pnt_pass_stats, clamps);
  FIELD(pnt_pass_stats, invalid);
  FIELD(pnt_pass_stats, dropped);
  FIELD(pnt_pass_stats, cells_exceeded);
  FIELD(pnt_pass_stats, cells_raised);
  FIELD(pnt_pass_stats, max_excess);
  FIELD(pnt_pass_stats, max_excess_cell);
  FIELD(pnt_pass_stats, path_length);
  FIELD(pnt_pass_stats, initial_path_length);
  FIELD(pnt_pass_stats, initial_path_fraction);

  STRUCT(pnt_schedule_desc);
  FIELD(pnt_schedule_desc, discovery_rounds);
  FIELD(pnt_schedule_desc, discovery_budget);
  FIELD(pnt_schedule_desc, warmup);
  FIELD(pnt_schedule_desc, warmup_max_share);
  FIELD(pnt_schedule_desc, settle_clamp_rate);
  FIELD(pnt_schedule_desc, settle_fraction_change);

  printf("struct pnt_status size %zu align %zu\n", sizeof(pnt_status),
         alignof(pnt_status));
  ENUM(PNT_OK);
  ENUM(PNT_ERROR_INVALID_ARGUMENT);
  ENUM(PNT_ERROR_OUT_OF_MEMORY);
  ENUM(PNT_ERROR_TOO_LARGE);
  ENUM(PNT_ERROR_IO);
  ENUM(PNT_ERROR_CORRUPT_DATA);
  ENUM(PNT_ERROR_UNSUPPORTED_VERSION);
  ENUM(PNT_ERROR_MISMATCH);
  ENUM(PNT_ERROR_OUT_OF_RANGE);
  ENUM(PNT_ERROR_CANCELLED);
  return 0;
}
