// SPDX-License-Identifier: Apache-2.0
// simd_api.cc — the C API of the SIMD tracker: checks, grid view, ray set-up
// and the Highway target controls. The vector code is in simd_kernels.cc.
#include <hwy/highway.h>
#include <hwy/targets.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "pnt_fail.h"
#include "simd_internal.h"

#include <pnt/pnt_kernel.h>

#ifdef PNT_SIMD_HAVE_NANOVDB
#include <nanovdb/NanoVDB.h>
#endif

namespace pnt_simd {
namespace {

// Face positions per axis, float, from the same formula as pnt's DDA.
struct FaceTable {
  std::vector<float> all; // x faces, then y, then z
};

void BuildView(const pnt_grid *grid, GridView *view, FaceTable *table) {
  pnt_grid_desc d;
  pnt_grid_get_desc(grid, &d);
  table->all.clear();
  table->all.reserve(d.resolution[0] + d.resolution[1] + d.resolution[2] + 3u);
  for (int a = 0; a < 3; ++a) {
    view->box_min[a] = d.box_min[a];
    view->box_max[a] = d.box_max[a];
    view->res[a] = (int32_t)d.resolution[a];
    view->face_offset[a] = (int32_t)table->all.size();
    const double lo = d.box_min[a], hi = d.box_max[a];
    for (uint32_t i = 0; i <= d.resolution[a]; ++i)
      table->all.push_back((float)(i == 0 ? lo : i >= d.resolution[a]
                                     ? hi : lo + (hi - lo) * ((double)i / (double)d.resolution[a])));
  }
  view->all_faces = table->all.data();
  for (int a = 0; a < 3; ++a) view->faces[a] = view->all_faces + view->face_offset[a];
  view->majorants = pnt_grid_majorants(grid);
  view->controls = pnt_grid_controls(grid);  // NULL without a control
  view->floors = pnt_grid_floors(grid);
  view->cell_count = pnt_grid_cell_count(grid);
}

// pnt_medium_validate scans every voxel value of a VOXELS medium (262k for
// a 64^3 grid): far too slow for every packet a renderer traces. The last
// medium that passed is remembered per thread (its struct bytes); the same
// struct again is not re-scanned. Voxel values changed in place afterwards
// are still safe: the kernels treat NaN/negative/Inf densities like the
// scalar tracker (0 / majorant, counted invalid).
bool MediumIsValid(const pnt_medium *m) {
  thread_local pnt_medium last;
  thread_local bool have_last = false;
  if (have_last && std::memcmp(&last, m, sizeof last) == 0) return true;
  if (pnt_medium_validate(m) != PNT_OK) return false;
  std::memcpy(&last, m, sizeof last);
  have_last = true;
  return true;
}

// A NanoVDB float grid in memory: aligned, the magic number, float values.
pnt_status CheckNanoVdb(const void *grid) {
#ifdef PNT_SIMD_HAVE_NANOVDB
  if (reinterpret_cast<uintptr_t>(grid) % NANOVDB_DATA_ALIGNMENT != 0)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "nanovdb_grid is not 32-byte aligned");
  const auto *g = static_cast<const nanovdb::NanoGrid<float> *>(grid);
  if (!g->isValid())
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "nanovdb_grid: not a NanoVDB grid (bad magic)");
  if (g->gridType() != nanovdb::GridType::Float)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "nanovdb_grid: not a float grid");
  return PNT_OK;
#else
  (void)grid;
  return pnt_fail(PNT_ERROR_UNSUPPORTED_VERSION, "pnt_simd was built without NanoVDB");
#endif
}

// pnt's packet densities write nothing for a NULL packet, user pointer or
// array, or width 0 (the tracker zeroes the outputs first: density 0).
bool PacketIsUsable(const pnt_density_packet *p) {
  return p && p->user && p->width && p->valid && p->x && p->y && p->z && p->density;
}

// pnt's own packet densities set up without what they evaluate (a NULL
// medium, a pnt_scalar_density without its function): refused before the
// walk instead of tracking a silent density of 0.
bool DensityIsUsable(const pnt_packet_density &d) {
  if (d.evaluate == &pnt_simd_medium_density) return d.user != nullptr;
  if (d.evaluate == &pnt_simd_scalar_density)
    return d.user && static_cast<const pnt_scalar_density *>(d.user)->density;
  return true;
}

// A C caller may store any int in an enum field (mode = 77); in C++ loading
// such a value as the enum type is undefined behaviour (UBSan
// -fsanitize=enum). The field's bytes are read as an int and checked as
// integers before any enum-typed load.
static_assert(sizeof(pnt_majorant_mode) == sizeof(int), "C enums are int-sized");
static_assert(sizeof(pnt_transmittance_estimator) == sizeof(int), "C enums are int-sized");
static_assert(sizeof(pnt_medium_kind) == sizeof(int), "C enums are int-sized");
template <typename Enum> int EnumBits(const Enum *field) {
  int v;
  std::memcpy(&v, field, sizeof v);
  return v;
}

bool ModeIsValid(const pnt_simd_tracker *tr) {
  const int mode = EnumBits(&tr->mode);
  return mode == PNT_MAJORANT_FIXED || mode == PNT_MAJORANT_CLAMPED ||
         mode == PNT_MAJORANT_PROGRESSIVE;
}

int RayIsValid(const float o[3], const float d[3], float t_min, float t_max) {
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(o[a]) || !std::isfinite(d[a])) return 0;
  return std::isfinite(t_min) && !std::isnan(t_max) && t_max >= t_min;
}

pnt_status Prepare(pnt_simd_tracker *tr, const pnt_ray_batch *rays,
                   pnt_rng *rngs, void *out, Job *job, FaceTable *table,
                   std::vector<uint8_t> *valid) {
  if (!tr || !rays || !rngs || !out)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "NULL tracker, rays, rngs or output");
  if (!tr->grid || (!tr->density.evaluate && !tr->medium && !tr->nanovdb_grid))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "tracker has no grid or density");
  if (rays->count && (!rays->origins || !rays->directions))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "ray batch without origins/directions");
  if (tr->density.evaluate) {
    if (!DensityIsUsable(tr->density))
      return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                  "density.user is NULL, or its pnt_scalar_density has no density function");
  } else if (tr->nanovdb_grid) {
    pnt_status st = CheckNanoVdb(tr->nanovdb_grid);
    if (st != PNT_OK) return st;
  } else if (!MediumIsValid(tr->medium)) {
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "%s", pnt_last_error_message());
  }
  if (!ModeIsValid(tr))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "unknown majorant mode");
  if (!(tr->adaptive_floor > 0.0f && tr->adaptive_floor <= 1.0f))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "adaptive_floor must be in (0, 1]");
  if (!(tr->density_scale >= 0.0f && tr->density_scale < INFINITY))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "density_scale must be finite and >= 0");
  if (!(tr->probe_rate >= 0.0f && tr->probe_rate < INFINITY) ||
      !(tr->probe_decay >= 0.0f && tr->probe_decay < INFINITY))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "probe_rate and probe_decay must be finite, >= 0");
  if (tr->mode == PNT_MAJORANT_PROGRESSIVE) {
    if (!tr->recorder)
      return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "progressive mode needs the thread's recorder");
    if (pnt_recorder_grid(tr->recorder) != tr->grid)
      return pnt_fail(PNT_ERROR_MISMATCH, "recorder is bound to another grid");
  }
  std::memset(job, 0, sizeof *job);
  job->mode = tr->mode;
  job->walk_on = tr->walk_on;
  job->adaptive_floor = tr->adaptive_floor;
  job->density_scale = tr->density_scale;
  job->recorder = tr->recorder;
  if (tr->density.evaluate) {
    job->density = tr->density;
  } else if (tr->nanovdb_grid) {
    job->nanovdb = tr->nanovdb_grid; // the kernel builds its packet density
  } else {
    job->density = pnt_simd_medium_packet(tr->medium);
  }
  if (tr->mode == PNT_MAJORANT_PROGRESSIVE && tr->probe_rate > 0.0f) {
    // The scalar tracker's probe probability, to the bit (pnt_tr_begin).
    const double n = (double)pnt_grid_pass_count(tr->grid);
    const double p = (double)tr->probe_rate / std::pow(1.0 + n, (double)tr->probe_decay);
    job->probe_probability = p < 1.0 ? (float)p : 1.0f;
  }
  // Cells still at it: probed, and counted in the indicator (every mode).
  job->initial_majorant = pnt_grid_initial_majorant(tr->grid);
  job->cell_flags = pnt_grid_cell_flags(tr->grid);
  pnt_learn_desc learn;
  pnt_grid_get_learning(tr->grid, &learn);
  job->observe = tr->mode == PNT_MAJORANT_PROGRESSIVE && (learn.flags & PNT_LEARN_OBSERVE);
  BuildView(tr->grid, &job->grid, table);
  const bool control = job->grid.controls && job->grid.floors;
  job->control_stats = tr->mode == PNT_MAJORANT_PROGRESSIVE && control;
  job->rays = rays;
  job->rngs = rngs;
  valid->assign(rays->count, 1);
  pnt_status st = PNT_OK;
  for (size_t i = 0; i < rays->count; ++i) {
    const float tmin = rays->t_min ? rays->t_min[i] : 0.0f;
    const float tmax = rays->t_max ? rays->t_max[i] : INFINITY;
    if (!RayIsValid(rays->origins + 3 * i, rays->directions + 3 * i, tmin, tmax)) {
      (*valid)[i] = 0;
      st = pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                "invalid ray (NaN/Inf origin or direction, or bad t range)");
    }
  }
  job->valid = valid->data();
  job->ray_path = tr->ray_path_lengths;
  job->ray_initial_path = tr->ray_initial_path_lengths;
  for (size_t i = 0; i < rays->count; ++i) {
    if (job->ray_path) job->ray_path[i] = 0.0;
    if (job->ray_initial_path) job->ray_initial_path[i] = 0.0;
  }
  return st;
}

void AddCounts(pnt_simd_tracker *tr, const Job &job, size_t calls) {
  tr->counts.evaluations += job.counts.evaluations;
  tr->counts.exceeded += job.counts.exceeded;
  tr->counts.invalid += job.counts.invalid;
  tr->counts.segments += job.counts.segments;
  tr->counts.probes += job.counts.probes;
  tr->counts.probe_exceeded += job.counts.probe_exceeded;
  tr->counts.path_length += job.counts.path_length;
  tr->counts.initial_path_length += job.counts.initial_path_length;
  tr->counts.calls += calls;
}

// The scalar trackers' work-bound error, when a ray of the call passed it.
pnt_status OverBudget(const Job &job) {
  if (!job.over_budget) return PNT_OK;
  return pnt_fail(PNT_ERROR_TOO_LARGE,
              "a ray needs more than PNT_TRACKER_MAX_EXPECTED_STEPS expected tentative "
              "steps (zero or tiny direction with an infinite or huge t range, or an "
              "outlier majorant): stopped, estimate 0 / escaped with weight 0");
}

// The scalar tracker's rule (pnt_estimate_transmittance): an estimate that
// is not finite (FIXED mode, densities far above the majorant) becomes 0 and
// the call returns OUT_OF_RANGE. Over-budget and invalid rays are already 0.
size_t ZeroOverflowed(size_t n, float *estimates) {
  size_t overflowed = 0;
  for (size_t i = 0; i < n; ++i)
    if (!std::isfinite(estimates[i])) {
      estimates[i] = 0.0f;
      ++overflowed;
    }
  return overflowed;
}

pnt_status OverflowError(size_t overflowed) {
  if (!overflowed) return PNT_OK;
  return pnt_fail(PNT_ERROR_OUT_OF_RANGE,
                       "transmittance weight overflowed on %zu ray(s) (densities far above "
                       "the fixed majorant): estimate set to 0", overflowed);
}

}  // namespace


int StartRay(const GridView &g, const float o[3], const float d[3], float t_min,
             float t_max, RayStart *out) {
  // The clip and the entry cell exactly as pnt's DDA (double precision).
  double lo_t = t_min, hi_t = t_max;
  for (int a = 0; a < 3; ++a) {
    const double oa = o[a], da = d[a], lo = g.box_min[a], hi = g.box_max[a];
    if (da == 0.0) {
      if (oa < lo || oa > hi) return 0;
      continue;
    }
    double ta = (lo - oa) / da, tb = (hi - oa) / da;
    if (ta > tb) std::swap(ta, tb);
    if (ta > lo_t) lo_t = ta;
    if (tb < hi_t) hi_t = tb;
  }
  if (!(hi_t > lo_t)) return 0;
  out->t0 = (float)lo_t;
  out->t1 = (float)hi_t;
  for (int a = 0; a < 3; ++a) {
    const double da = d[a];
    out->inv_dir[a] = da != 0.0 ? (float)(1.0 / da) : 0.0f;
    out->step[a] = da > 0.0 ? 1 : (da < 0.0 ? -1 : 0);
    const double p = std::isfinite(lo_t) ? (double)o[a] + lo_t * da : (double)o[a];
    const double lo = g.box_min[a], hi = g.box_max[a];
    const int32_t res = g.res[a];
    const double f = (p - lo) / (hi - lo) * res;
    const int32_t c = f <= 0.0 ? 0 : (f >= res ? res - 1 : (int32_t)f);
    out->cell[a] = c;
    if (out->step[a] == 0) {
      out->next_t[a] = INFINITY;
    } else {
      const int32_t face = out->step[a] > 0 ? c + 1 : c;
      out->next_t[a] = (float)(((double)g.faces[a][face] - (double)o[a]) * (1.0 / da));
    }
  }
  return 1;
}

}  // namespace pnt_simd

using namespace pnt_simd;

extern "C" {

void pnt_simd_tracker_init(pnt_simd_tracker *tracker, const pnt_grid *grid,
                           const pnt_medium *medium) {
  if (!tracker) return;
  std::memset(tracker, 0, sizeof *tracker);
  tracker->grid = grid;
  tracker->medium = medium;
  tracker->mode = PNT_MAJORANT_FIXED;
  tracker->walk_on = 1;
  tracker->adaptive_floor = PNT_K_ADAPTIVE_FLOOR;
  tracker->probe_decay = 1.0f;
  tracker->density_scale = 1.0f;
}

void pnt_simd_medium_density(const pnt_density_packet *packet) {
  if (PacketIsUsable(packet)) MediumDensity(packet);
}

pnt_packet_density pnt_simd_medium_packet(const pnt_medium *medium) {
  pnt_packet_density p{};  // every field defined, also ones added later
  p.evaluate = &pnt_simd_medium_density;
  p.user = const_cast<pnt_medium *>(medium);
  const int kind = medium ? EnumBits(&medium->kind) : -1; // any int from C
  p.expensive = kind == PNT_MEDIUM_CLOUD || kind == PNT_MEDIUM_GAUSSIANS ||
                kind == PNT_MEDIUM_SINE;
  return p;
}

void pnt_simd_scalar_density(const pnt_density_packet *packet) {
  if (!PacketIsUsable(packet)) return;
  const auto *s = static_cast<const pnt_scalar_density *>(packet->user);
  if (!s->density) return; // as a NULL user: nothing written
  for (unsigned i = 0; i < packet->width; ++i) {
    if (!packet->valid[i]) continue;
    const float p[3] = {packet->x[i], packet->y[i], packet->z[i]};
    packet->density[i] = s->density(s->user, p);
  }
}

int pnt_simd_has_nanovdb(void) {
#ifdef PNT_SIMD_HAVE_NANOVDB
  return 1;
#else
  return 0;
#endif
}

pnt_status pnt_simd_estimate_transmittance(pnt_simd_tracker *tracker,
                                           pnt_transmittance_estimator est,
                                           const pnt_ray_batch *rays,
                                           pnt_rng *rngs, float *estimates) {
  const int est_id = EnumBits(&est);
  if (est_id < PNT_ESTIMATOR_RATIO || est_id > PNT_ESTIMATOR_ADAPTIVE_RATIO)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "unknown transmittance estimator");
  Job job;
  FaceTable table;
  std::vector<uint8_t> valid;
  pnt_status st = Prepare(tracker, rays, rngs, estimates, &job, &table, &valid);
  if (st != PNT_OK && valid.empty()) return st;
  for (size_t i = 0; i < rays->count; ++i)
    if (!valid[i]) estimates[i] = 0.0f;
  job.task = kTransmittance;
  job.estimator = est;
  job.learned_control = est == PNT_ESTIMATOR_RESIDUAL_RATIO && job.grid.controls &&
                        job.grid.floors;
  job.estimates = estimates;
  RunJob(&job);
  AddCounts(tracker, job, rays->count);
  // Every ray's estimate is set; one status per call, the first that
  // applies: an invalid ray, the work bound, an overflowed weight.
  const size_t overflowed = ZeroOverflowed(rays->count, estimates);
  if (st != PNT_OK) return st;
  st = OverBudget(job);
  return st != PNT_OK ? st : OverflowError(overflowed);
}

pnt_status pnt_simd_sample_free_flight(pnt_simd_tracker *tracker,
                                       const pnt_ray_batch *rays,
                                       pnt_rng *rngs, pnt_collision *out) {
  Job job;
  FaceTable table;
  std::vector<uint8_t> valid;
  pnt_status st = Prepare(tracker, rays, rngs, out, &job, &table, &valid);
  if (st != PNT_OK && valid.empty()) return st;
  for (size_t i = 0; i < rays->count; ++i)
    if (!valid[i]) {
      std::memset(&out[i], 0, sizeof out[i]);
      out[i].t = rays->t_max ? rays->t_max[i] : INFINITY;
    }
  job.task = kFreeFlight;
  job.estimator = PNT_ESTIMATOR_TRACK_LENGTH;
  job.collisions = out;
  RunJob(&job);
  AddCounts(tracker, job, rays->count);
  return st != PNT_OK ? st : OverBudget(job);
}

const char *pnt_simd_compiled_targets(void) {
  // Built once, thread-safely (a function-local static is initialised
  // exactly once, C++11 [stmt.dcl]); read-only afterwards.
  static const std::string compiled = [] {
    std::string names;
    for (int64_t t = HWY_TARGETS; t; t &= t - 1) {
      if (!names.empty()) names += ' ';
      names += hwy::TargetName(t & ~(t - 1));
    }
    return names;
  }();
  return compiled.c_str();
}

const char *pnt_simd_chosen_target(void) {
  const int64_t supported = hwy::SupportedTargets() & HWY_TARGETS;
  return hwy::TargetName(supported & ~(supported - 1)); // best = lowest bit
}

unsigned pnt_simd_lanes(void) { return ChosenLanes(); }

int pnt_simd_force_target(const char *name) {
  if (!name || !*name) {
    hwy::SetSupportedTargetsForTest(0);
    hwy::GetChosenTarget().Update(hwy::SupportedTargets());
    return 1;
  }
  hwy::SetSupportedTargetsForTest(0);
  const int64_t cpu = hwy::SupportedTargets();
  for (int64_t t = HWY_TARGETS; t; t &= t - 1) {
    const int64_t bit = t & ~(t - 1);
    if (std::strcmp(hwy::TargetName(bit), name) == 0) {
      if (!(cpu & bit)) return 0;
      hwy::SetSupportedTargetsForTest(bit);
      hwy::GetChosenTarget().Update(hwy::SupportedTargets());
      return 1;
    }
  }
  return 0;
}


}  // extern "C"
