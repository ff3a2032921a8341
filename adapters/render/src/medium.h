/* SPDX-License-Identifier: Apache-2.0 */
// medium.h — one heterogeneous medium as the renderer sees it: a black-box
// extinction in medium space (what the trackers call), its albedo and phase,
// the box the majorant grid covers, and the oracle (per-cell maxima).
#ifndef PNT_RENDER_MEDIUM_H
#define PNT_RENDER_MEDIUM_H

#include "scene.h"

#include <pnt/pnt.h>
#include <pnt/pnt_media.h>

#include <memory>
#include <string>
#include <vector>

struct pnt_vdb_volume;

namespace pntr {

class Hasher;

class Medium {
 public:
  ~Medium();
  // Builds the medium of `desc`, bounded by the scene's boundary shape (its
  // box in medium space clips the grid box). Loads .vdb/.nvdb files.
  // Errors: a pnt_status, the message in pnt_last_error_message().
  static pnt_status create(const MediumDesc &desc, const Boundary &boundary,
                           std::unique_ptr<Medium> *out, std::vector<std::string> *warnings);
  // An analytic pnt_media test medium (tests), extinction = density * k.
  static pnt_status create_analytic(const pnt_medium &m, float k, Rgb albedo, float g,
                                    const Boundary &boundary, std::unique_ptr<Medium> *out);

  // Extinction (per unit of ray parameter of a unit-length render-space
  // direction) at a medium-space point; the pnt_density_fn of the trackers.
  static float extinction_fn(void *user, const float p[3]);
  float extinction(const float p[3]) const;

  // Oracle majorants for a res^3 grid over box(): per-cell maximum of the
  // extinction. `exact` says whether it is a bound (false: an estimate).
  pnt_status oracle(const uint32_t res[3], std::vector<float> *out, bool *exact) const;
  // The largest extinction anywhere, if known (vdb, grid, analytic); else an
  // estimate (cloud) and *exact = false.
  float max_extinction(bool *exact) const;

  // The pnt_medium behind the extinction, if there is one (cloud and
  // analytic media): extinction = *scale x pnt_medium_density; else NULL.
  // Lets the SIMD path evaluate it vectorised.
  const pnt_medium *vector_medium(float *scale) const;
  // The NanoVDB float grid behind a vdb medium (extinction = *scale x its
  // density), else NULL: the SIMD path samples it with per-lane accessors.
  const void *nanovdb_grid(float *scale) const;

  // Adds what the renderer reads of this medium to h (the checkpoint
  // fingerprint): its data (uniformgrid and voxel samples), its
  // parameters, and a dense sampling of the extinction over box() (a
  // volume file's content, a procedural density). 32^3 lookups.
  void hash_content(Hasher &h) const;

  const float *box_min() const { return lo_; }
  const float *box_max() const { return hi_; }
  Rgb albedo() const { return albedo_; }
  float g() const { return g_; }
  const Mat4 &medium_from_render() const { return medium_from_render_; }

 private:
  Medium() = default;
  pnt_status finish_box(const Boundary &boundary, const float support_lo[3],
                        const float support_hi[3]);
  float unit_density(const float p[3]) const;

  MediumType type_ = MediumType::Cloud;
  bool analytic_ = false;
  pnt_medium pm_{};                   // cloud and analytic media
  pnt_vdb_volume *vdb_ = nullptr;     // vdb media
  std::vector<float> grid_;           // uniformgrid samples
  int n_[3] = {1, 1, 1};
  float glo_[3] = {0, 0, 0}, ghi_[3] = {1, 1, 1};  // uniformgrid box
  float k_ = 1.0f;                    // sigma_t * scale
  Rgb albedo_{1, 1, 1};
  float g_ = 0.0f;
  float lo_[3], hi_[3];               // majorant grid box (medium space)
  Mat4 medium_from_render_;
};

// Ray/boundary intersection in render space: the parameter range inside the
// (convex) boundary, clipped to t >= 0. False when the ray misses it.
bool intersect_boundary(const Boundary &b, const Mat4 &object_from_render, Vec3 o, Vec3 d,
                        float *t0, float *t1);

}  // namespace pntr

#endif
