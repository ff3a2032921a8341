/* SPDX-License-Identifier: Apache-2.0 */
/* Private to libpnt: the schedule's state (schedule.c) and what its byte
 * format (schedule_state.c) shares with it. */
#ifndef PNT_SCHEDULE_INTERNAL_H
#define PNT_SCHEDULE_INTERNAL_H

#include "pnt_internal.h"

#include <pnt/pnt_schedule.h>

/* The state behind the opaque handle (pnt_schedule.h). */
struct pnt_schedule {
  pnt_schedule_desc desc;
  uint64_t image_passes;       /* N of the render (0: open-ended)          */
  uint32_t rounds;             /* discovery rounds done                    */
  double discovery_evaluations;/* their evaluations                        */
  double last_round_evaluations;
  uint64_t passes;             /* image-phase passes done (warm-up too)    */
  uint64_t warmup_passes;      /* of them, warm-up                         */
  uint64_t entered_passes;     /* of them, in the image                    */
  double entered_samples;      /* the image's total weight                 */
  int warming;                 /* 1: the next pass is warm-up              */
  int last_settled;            /* the last record was settled              */
  int warmup_settled;          /* the warm-up ended by a settled record,
                                  not at its cap (set_image_passes)        */
  uint64_t last_clamps;        /* clamps of the last record                */
  int have_fraction;
  double last_fraction;        /* initial_path_fraction of the last record */
};

/* OK, or INVALID_ARGUMENT with the message set. */
pnt_status pnt_schedule_check_desc(const pnt_schedule_desc *desc);
/* The most warm-up passes of a render of n image passes. */
uint64_t pnt_schedule_cap_for(const pnt_schedule *s, uint64_t n);

#endif
