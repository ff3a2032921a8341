/* SPDX-License-Identifier: Apache-2.0 */
/*
 * pnt.h — progressive null-tracking (Misso et al., SIGGRAPH 2023).
 *
 * pnt lets null-scattering volume renderers use majorants that do not bound
 * the density: it CLAMPS every density evaluation to a piecewise-constant
 * majorant grid, RECORDS by how much each cell was exceeded (per thread),
 * RAISES those cells at pass boundaries, and the renderer AVERAGES the
 * passes, which is consistent. pnt never evaluates the density itself.
 *
 * One pass, the data flow (renderer -> grid -> tracker -> clamp -> recorder
 * -> merge -> grid):
 *
 *   pnt_grid_desc desc; pnt_grid_desc_init(&desc);   // box, res, 0.01, delta
 *   pnt_grid *grid; pnt_grid_create(&desc, &grid);
 *   pnt_recorder *rec[T];                            // one per thread
 *   for each pass:
 *     in each thread t, for each ray:
 *       pnt_segment_iterator it; pnt_segment s;
 *       pnt_segment_iterator_init(&it, grid, o, d, 0, INFINITY);
 *       while (pnt_segment_iterator_next(&it, &s))
 *         ... sample tentative points in [s.t0, s.t1) with rate s.majorant;
 *         mu = pnt_clamp(rec[t], s.cell, density(x));  // clamped density
 *     pnt_grid_end_pass(grid, rec, T, &stats);        // raise; one thread
 *   average the passes' images.
 *
 * Headers: pnt_common.h (versions, status, errors), pnt_grid.h (the grid),
 * pnt_traversal.h (segments), pnt_recorder.h (clamp + record), pnt_pass.h
 * (the merge), pnt_io.h (save/load).
 */
#ifndef PNT_H
#define PNT_H

#include "pnt_common.h"
#include "pnt_grid.h"
#include "pnt_io.h"
#include "pnt_pass.h"
#include "pnt_recorder.h"
#include "pnt_schedule.h"
#include "pnt_traversal.h"

#endif /* PNT_H */
