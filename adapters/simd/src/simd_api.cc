// SPDX-License-Identifier: Apache-2.0
// simd_api.cc — the C API of the SIMD tracker: checks, grid view, ray set-up
// and the Highway target controls. The vector code is in simd_kernels.cc.
#include <hwy/highway.h>
#include <hwy/targets.h>

#include <cmath>
#include <cstring>
#include <new>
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

bool ModeIsValid(const pnt_majorant_mode *mode) {
  const int m = EnumBits(mode);
  return m >= 0 && m < PNT_K_MODE_COUNT; // the kernel header's list
}

int RayIsValid(const float o[3], const float d[3], float t_min, float t_max) {
  return pnt_k_ray_valid(o[0], o[1], o[2], d[0], d[1], d[2], t_min, t_max);
}

// The tracker's settings and its one density source, checked in full (a
// VOXELS medium's values are scanned): at commit, or on every call of the
// struct entry points.
pnt_status Validate(const pnt_simd_tracker *tr) {
  if (!tr->grid || (!tr->density.evaluate && !tr->medium && !tr->nanovdb_grid))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "tracker has no grid or density");
  if (tr->density.evaluate) {
    if (!DensityIsUsable(tr->density))
      return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                  "density.user is NULL, or its pnt_scalar_density has no density function");
  } else if (tr->nanovdb_grid) {
    pnt_status st = CheckNanoVdb(tr->nanovdb_grid);
    if (st != PNT_OK) return st;
  } else if (pnt_medium_validate(tr->medium) != PNT_OK) {
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "%s", pnt_last_error_message());
  }
  if (!ModeIsValid(&tr->mode))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "unknown majorant mode");
  if (!(tr->adaptive_floor > 0.0f && tr->adaptive_floor <= 1.0f))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "adaptive_floor must be in (0, 1]");
  if (!(tr->density_scale >= 0.0f && tr->density_scale < INFINITY))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "density_scale must be finite and >= 0");
  if (!(tr->probe_rate >= 0.0f && tr->probe_rate < INFINITY) ||
      !(tr->probe_decay >= 0.0f && tr->probe_decay < INFINITY))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "probe_rate and probe_decay must be finite, >= 0");
  return PNT_OK;
}

// One call's job from validated settings `tr` (its recorder and per-ray
// outputs are the call's), the grid view, and the rays (checked here).
pnt_status Setup(const pnt_simd_tracker *tr, const GridView &view, const pnt_ray_batch *rays,
                 pnt_rng *rngs, void *out, Job *job, std::vector<uint8_t> *valid) {
  if (!rays || !rngs || !out)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "NULL tracker, rays, rngs or output");
  if (rays->count && (!rays->origins || !rays->directions))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "ray batch without origins/directions");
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
  if (tr->mode == PNT_MAJORANT_PROGRESSIVE && tr->probe_rate > 0.0f)
    job->probe_probability = pnt_k_probe_probability(
        tr->probe_rate, tr->probe_decay, (double)pnt_grid_pass_count(tr->grid));
  // Cells still at it: probed, and counted in the indicator (every mode).
  job->initial_majorant = pnt_grid_initial_majorant(tr->grid);
  job->cell_flags = pnt_grid_cell_flags(tr->grid);
  pnt_learn_desc learn;
  pnt_grid_get_learning(tr->grid, &learn);
  job->observe = tr->mode == PNT_MAJORANT_PROGRESSIVE && (learn.flags & PNT_LEARN_OBSERVE);
  job->grid = view;
  job->grid.majorants = pnt_grid_majorants(tr->grid); // read at call time
  job->grid.controls = pnt_grid_controls(tr->grid);   // NULL without a control
  job->grid.floors = pnt_grid_floors(tr->grid);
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

void AddCounts(pnt_tracker_counts *to, const Job &job, size_t calls) {
  to->evaluations += job.counts.evaluations;
  to->exceeded += job.counts.exceeded;
  to->invalid += job.counts.invalid;
  to->segments += job.counts.segments;
  to->probes += job.counts.probes;
  to->probe_exceeded += job.counts.probe_exceeded;
  to->path_length += job.counts.path_length;
  to->initial_path_length += job.counts.initial_path_length;
  to->calls += calls;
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

// The two calls over validated settings and a grid view; counts gain the
// call's counts.
pnt_status Transmittance(const pnt_simd_tracker *tr, const GridView &view,
                         pnt_tracker_counts *counts, pnt_transmittance_estimator est,
                         const pnt_ray_batch *rays, pnt_rng *rngs, float *estimates) {
  const int est_id = EnumBits(&est);
  if (!(est_id >= 0 && est_id < PNT_ESTIMATOR_COUNT)) // the kernel header's list
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "unknown transmittance estimator");
  Job job;
  std::vector<uint8_t> valid;
  pnt_status st = Setup(tr, view, rays, rngs, estimates, &job, &valid);
  if (st != PNT_OK && valid.empty()) return st;
  for (size_t i = 0; i < rays->count; ++i)
    if (!valid[i]) estimates[i] = 0.0f;
  job.task = kTransmittance;
  job.estimator = est;
  job.learned_control = est == PNT_ESTIMATOR_RESIDUAL_RATIO && job.grid.controls &&
                        job.grid.floors;
  job.estimates = estimates;
  RunJob(&job);
  AddCounts(counts, job, rays->count);
  // Every ray's estimate is set; one status per call, the first that
  // applies: an invalid ray, the work bound, an overflowed weight.
  const size_t overflowed = ZeroOverflowed(rays->count, estimates);
  if (st != PNT_OK) return st;
  st = OverBudget(job);
  return st != PNT_OK ? st : OverflowError(overflowed);
}

pnt_status FreeFlight(const pnt_simd_tracker *tr, const GridView &view,
                      pnt_tracker_counts *counts, const pnt_ray_batch *rays, pnt_rng *rngs,
                      pnt_collision *out) {
  Job job;
  std::vector<uint8_t> valid;
  pnt_status st = Setup(tr, view, rays, rngs, out, &job, &valid);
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
  AddCounts(counts, job, rays->count);
  return st != PNT_OK ? st : OverBudget(job);
}

// A call of the struct entry points: the whole struct validated and the
// grid viewed for this one call (the committed object does both once).
struct StructCall {
  GridView view;
  FaceTable table;
};

pnt_status BeginStructCall(const pnt_simd_tracker *tr, StructCall *c) {
  if (!tr) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "NULL tracker, rays, rngs or output");
  const pnt_status st = Validate(tr);
  if (st == PNT_OK) BuildView(tr->grid, &c->view, &c->table);
  return st;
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
    const int32_t c = pnt_k_entry_cell_d(f, res);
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
  StructCall c;
  const pnt_status st = BeginStructCall(tracker, &c);
  return st != PNT_OK ? st
                      : Transmittance(tracker, c.view, &tracker->counts, est, rays, rngs,
                                      estimates);
}

pnt_status pnt_simd_sample_free_flight(pnt_simd_tracker *tracker,
                                       const pnt_ray_batch *rays,
                                       pnt_rng *rngs, pnt_collision *out) {
  StructCall c;
  const pnt_status st = BeginStructCall(tracker, &c);
  return st != PNT_OK ? st : FreeFlight(tracker, c.view, &tracker->counts, rays, rngs, out);
}

}  // extern "C"

// The committed tracker: the settings as a pnt_simd_tracker (recorder and
// per-ray outputs unused: they are each call's), how many density sources
// were set, and after commit the grid view with its face tables.
struct pnt_simd_object {
  pnt_simd_tracker settings;
  int sources = 0;
  bool committed = false;
  GridView view{};
  FaceTable table;
};

namespace {

// A setter's common checks: an object that can still change.
pnt_status Settable(const pnt_simd_object *obj) {
  if (!obj) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "SIMD tracker object is NULL");
  if (obj->committed)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                "SIMD tracker object is committed (read-only): create another one");
  return PNT_OK;
}

// The one density source: a second one is refused, the first is kept.
pnt_status AddSource(pnt_simd_object *obj, const void *what) {
  pnt_status st = Settable(obj);
  if (st != PNT_OK) return st;
  if (!what) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "density source is NULL");
  if (obj->sources)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                "SIMD tracker object already has a density source (one per object)");
  obj->sources = 1;
  return PNT_OK;
}

// The calls' common checks: a committed object and a call state.
pnt_status Usable(const pnt_simd_object *obj, const pnt_simd_call *call) {
  if (!obj || !call) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "NULL SIMD tracker object or call");
  if (!obj->committed)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "SIMD tracker object is not committed");
  return PNT_OK;
}

// The object's settings with this call's recorder and per-ray outputs.
pnt_simd_tracker ForCall(const pnt_simd_object *obj, const pnt_simd_call *call) {
  pnt_simd_tracker tr = obj->settings;
  tr.recorder = call->recorder;
  tr.ray_path_lengths = call->ray_path_lengths;
  tr.ray_initial_path_lengths = call->ray_initial_path_lengths;
  return tr;
}

}  // namespace

extern "C" {

pnt_status pnt_simd_object_create(const pnt_grid *grid, pnt_simd_object **out) {
  if (!out) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "out is NULL");
  *out = nullptr;
  if (!grid) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "grid is NULL");
  pnt_simd_object *obj = new (std::nothrow) pnt_simd_object;
  if (!obj) return pnt_fail(PNT_ERROR_OUT_OF_MEMORY, "cannot allocate the SIMD tracker object");
  pnt_simd_tracker_init(&obj->settings, grid, nullptr);
  *out = obj;
  return PNT_OK;
}

void pnt_simd_object_destroy(pnt_simd_object *obj) { delete obj; }

pnt_status pnt_simd_object_set_medium(pnt_simd_object *obj, const pnt_medium *medium) {
  pnt_status st = AddSource(obj, medium);
  if (st == PNT_OK) obj->settings.medium = medium;
  return st;
}

pnt_status pnt_simd_object_set_nanovdb(pnt_simd_object *obj, const void *nanovdb_grid) {
  pnt_status st = AddSource(obj, nanovdb_grid);
  if (st == PNT_OK) obj->settings.nanovdb_grid = nanovdb_grid;
  return st;
}

pnt_status pnt_simd_object_set_density(pnt_simd_object *obj, pnt_packet_density density) {
  pnt_status st = AddSource(obj, (const void *)density.evaluate);
  if (st == PNT_OK) obj->settings.density = density;
  return st;
}

pnt_status pnt_simd_object_set_density_scale(pnt_simd_object *obj, float scale) {
  pnt_status st = Settable(obj);
  if (st != PNT_OK) return st;
  if (!(scale >= 0.0f && scale < INFINITY))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "density_scale must be finite and >= 0");
  obj->settings.density_scale = scale;
  return PNT_OK;
}

pnt_status pnt_simd_object_set_mode(pnt_simd_object *obj, pnt_majorant_mode mode) {
  pnt_status st = Settable(obj);
  if (st != PNT_OK) return st;
  if (!ModeIsValid(&mode)) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "unknown majorant mode");
  obj->settings.mode = mode;
  return PNT_OK;
}

pnt_status pnt_simd_object_set_walk_on(pnt_simd_object *obj, int walk_on) {
  pnt_status st = Settable(obj);
  if (st == PNT_OK) obj->settings.walk_on = walk_on ? 1 : 0;
  return st;
}

pnt_status pnt_simd_object_set_adaptive_floor(pnt_simd_object *obj, float floor) {
  pnt_status st = Settable(obj);
  if (st != PNT_OK) return st;
  if (!(floor > 0.0f && floor <= 1.0f))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "adaptive_floor must be in (0, 1]");
  obj->settings.adaptive_floor = floor;
  return PNT_OK;
}

pnt_status pnt_simd_object_set_probes(pnt_simd_object *obj, float rate, float decay) {
  pnt_status st = Settable(obj);
  if (st != PNT_OK) return st;
  if (!(rate >= 0.0f && rate < INFINITY) || !(decay >= 0.0f && decay < INFINITY))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "probe_rate and probe_decay must be finite, >= 0");
  obj->settings.probe_rate = rate;
  obj->settings.probe_decay = decay;
  return PNT_OK;
}

pnt_status pnt_simd_object_commit(pnt_simd_object *obj) {
  pnt_status st = Settable(obj);
  if (st != PNT_OK) return st;
  st = Validate(&obj->settings);
  if (st != PNT_OK) return st;
  BuildView(obj->settings.grid, &obj->view, &obj->table);
  obj->committed = true;
  return PNT_OK;
}

pnt_status pnt_simd_object_estimate_transmittance(const pnt_simd_object *obj,
                                                  pnt_simd_call *call,
                                                  pnt_transmittance_estimator est,
                                                  const pnt_ray_batch *rays, pnt_rng *rngs,
                                                  float *estimates) {
  pnt_status st = Usable(obj, call);
  if (st != PNT_OK) return st;
  const pnt_simd_tracker tr = ForCall(obj, call);
  return Transmittance(&tr, obj->view, &call->counts, est, rays, rngs, estimates);
}

pnt_status pnt_simd_object_sample_free_flight(const pnt_simd_object *obj, pnt_simd_call *call,
                                              const pnt_ray_batch *rays, pnt_rng *rngs,
                                              pnt_collision *out) {
  pnt_status st = Usable(obj, call);
  if (st != PNT_OK) return st;
  const pnt_simd_tracker tr = ForCall(obj, call);
  return FreeFlight(&tr, obj->view, &call->counts, rays, rngs, out);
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
