// SPDX-License-Identifier: Apache-2.0
// medium.cpp — the renderer's media: pnt_media's procedural cloud (for the
// scene type "cloud"), OpenVDB/NanoVDB files (through pnt_vdb), pbrt-v4's
// "uniformgrid" (trilinear, samples at cell centres, as pbrt's SampledGrid),
// "homogeneous", and analytic pnt_media test media.
#include "medium.h"
#include "fingerprint.h"
#include "pnt_fail.h"

#include <pnt/pnt_trackers.h>
#include <pnt/pnt_vdb.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>

namespace pntr {

Medium::~Medium() { pnt_vdb_destroy(vdb_); }

static void box_of_boundary(const Boundary &b, const Mat4 &medium_from_render, float lo[3],
                            float hi[3]) {
  Vec3 olo = b.type == BoundaryType::Sphere ? Vec3(-b.radius, -b.radius, -b.radius) : b.lo;
  Vec3 ohi = b.type == BoundaryType::Sphere ? Vec3(b.radius, b.radius, b.radius) : b.hi;
  Mat4 m = medium_from_render * b.render_from_object;
  for (int k = 0; k < 3; ++k) { lo[k] = INFINITY; hi[k] = -INFINITY; }
  for (int c = 0; c < 8; ++c) {
    Vec3 p = m.point(Vec3((c & 1) ? ohi.x : olo.x, (c & 2) ? ohi.y : olo.y,
                          (c & 4) ? ohi.z : olo.z));
    for (int k = 0; k < 3; ++k) { lo[k] = std::min(lo[k], p[k]); hi[k] = std::max(hi[k], p[k]); }
  }
}

pnt_status Medium::finish_box(const Boundary &boundary, const float slo[3], const float shi[3]) {
  float blo[3], bhi[3];
  box_of_boundary(boundary, medium_from_render_, blo, bhi);
  for (int k = 0; k < 3; ++k) {
    lo_[k] = std::max(slo[k], blo[k]);
    hi_[k] = std::min(shi[k], bhi[k]);
    if (!(hi_[k] > lo_[k]) || !std::isfinite(lo_[k]) || !std::isfinite(hi_[k]))
      return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                      "the medium's density does not overlap its boundary shape");
  }
  return PNT_OK;
}

pnt_status Medium::create(const MediumDesc &d, const Boundary &boundary,
                          std::unique_ptr<Medium> *out, std::vector<std::string> *warnings) {
  std::unique_ptr<Medium> m(new Medium);
  m->type_ = d.type;
  if (!invert(d.render_from_medium, &m->medium_from_render_))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "%ssingular medium transform", d.where.c_str());
  // Scalar tracking extinction: the mean of the RGB sigma_t; the albedo
  // keeps each channel's sigma_s / sigma_t.
  Rgb st = d.sigma_a + d.sigma_s;
  float mean = (st.r + st.g + st.b) / 3.0f;
  if (!(mean > 0))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "%smedium \"%s\" has sigma_a + sigma_s = 0",
                    d.where.c_str(), d.name.c_str());
  if (std::fabs(st.r - st.g) > 1e-6f * mean || std::fabs(st.r - st.b) > 1e-6f * mean)
    warnings->push_back(d.where + "chromatic extinction of \"" + d.name +
                        "\" reduced to its RGB mean (albedo kept per channel)");
  m->k_ = mean * d.scale;
  for (int c = 0; c < 3; ++c) m->albedo_[c] = st[c] > 0 ? d.sigma_s[c] / st[c] : 0.0f;
  m->g_ = d.g;

  float slo[3], shi[3];
  switch (d.type) {
    case MediumType::Cloud: {
      pnt_medium &pm = m->pm_;
      pm.kind = PNT_MEDIUM_CLOUD;
      for (int k = 0; k < 3; ++k) { pm.box_min[k] = d.p0[k]; pm.box_max[k] = d.p1[k]; }
      pm.cloud_scale = d.density;
      pm.cloud_frequency = d.frequency;
      pm.cloud_threshold = 0.35f;
      pm.cloud_noise_amplitude = 0.8f * d.wispiness;
      pm.cloud_octaves = 5;
      pm.cloud_seed = 7;
      const pnt_status vs = pnt_medium_validate(&pm);
      if (vs != PNT_OK)
        return pnt_fail(vs, "%scloud: %s", d.where.c_str(), pnt_last_error_message());
      for (int k = 0; k < 3; ++k) { slo[k] = d.p0[k]; shi[k] = d.p1[k]; }
      break;
    }
    case MediumType::Vdb: {
      const pnt_status ls = pnt_vdb_load(d.filename.c_str(), d.gridname.c_str(), &m->vdb_);
      if (ls != PNT_OK) return pnt_fail(ls, "%s%s", d.where.c_str(), pnt_last_error_message());
      pnt_vdb_bounds(m->vdb_, slo, shi);
      break;
    }
    case MediumType::UniformGrid:
      m->grid_ = d.grid;
      m->n_[0] = d.nx; m->n_[1] = d.ny; m->n_[2] = d.nz;
      for (int k = 0; k < 3; ++k) {
        m->glo_[k] = slo[k] = d.p0[k];
        m->ghi_[k] = shi[k] = d.p1[k];
      }
      break;
    case MediumType::Homogeneous:
      for (int k = 0; k < 3; ++k) { slo[k] = -INFINITY; shi[k] = INFINITY; }
      break;
  }
  const pnt_status bs = m->finish_box(boundary, slo, shi);
  if (bs != PNT_OK) return pnt_fail(bs, "%s%s", d.where.c_str(), pnt_last_error_message());
  *out = std::move(m);
  return PNT_OK;
}

pnt_status Medium::create_analytic(const pnt_medium &pm, float k, Rgb albedo, float g,
                                   const Boundary &boundary, std::unique_ptr<Medium> *out) {
  pnt_status st = pnt_medium_validate(&pm);
  if (st != PNT_OK) return st;  // its message is the one to show
  std::unique_ptr<Medium> m(new Medium);
  m->analytic_ = true;
  m->pm_ = pm;
  m->k_ = k;
  m->albedo_ = albedo;
  m->g_ = g;
  if ((st = m->finish_box(boundary, pm.box_min, pm.box_max)) != PNT_OK) return st;
  *out = std::move(m);
  return PNT_OK;
}

float Medium::unit_density(const float p[3]) const {
  if (analytic_) return pnt_medium_density(&pm_, p);
  switch (type_) {
    case MediumType::Cloud: return pnt_medium_density(&pm_, p);
    case MediumType::Vdb: return pnt_vdb_density(vdb_, p);
    case MediumType::Homogeneous: return 1.0f;
    case MediumType::UniformGrid: {
      float s[3];
      int i[3];
      for (int k = 0; k < 3; ++k) {
        if (!(p[k] >= glo_[k] && p[k] <= ghi_[k])) return 0.0f;
        s[k] = (p[k] - glo_[k]) / (ghi_[k] - glo_[k]) * float(n_[k]) - 0.5f;
        i[k] = int(std::floor(s[k]));
        s[k] -= float(i[k]);
      }
      auto at = [&](int x, int y, int z) {
        if (x < 0 || y < 0 || z < 0 || x >= n_[0] || y >= n_[1] || z >= n_[2]) return 0.0f;
        return grid_[size_t(x) + size_t(n_[0]) * (size_t(y) + size_t(n_[1]) * size_t(z))];
      };
      float r = 0;
      for (int c = 0; c < 8; ++c) {
        int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
        float w = (dx ? s[0] : 1 - s[0]) * (dy ? s[1] : 1 - s[1]) * (dz ? s[2] : 1 - s[2]);
        if (w != 0) r += w * at(i[0] + dx, i[1] + dy, i[2] + dz);
      }
      return r;
    }
  }
  return 0.0f;
}

float Medium::extinction(const float p[3]) const { return k_ * unit_density(p); }

void Medium::hash_content(Hasher &h) const {
  h.add(type_), h.add(analytic_), h.add(k_), h.add(albedo_), h.add(g_);
  for (int a = 0; a < 3; ++a) h.add(lo_[a]), h.add(hi_[a]), h.add(n_[a]), h.add(glo_[a]), h.add(ghi_[a]);
  h.add(medium_from_render_);
  h.add(grid_);
  if (pm_.kind == PNT_MEDIUM_VOXELS && pm_.voxels)
    h.bytes(pm_.voxels, sizeof(float) * size_t(pm_.voxel_res[0]) * pm_.voxel_res[1] * pm_.voxel_res[2]);
  // The density itself on a jittered 32^3 lattice over the grid box: a
  // volume file's voxels, a procedural density's parameters, whatever the
  // source (the box centre alone missed a volume whose centre is empty).
  constexpr int n = 32;
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const int idx[3] = {x, y, z};
        float p[3];
        for (int a = 0; a < 3; ++a) {
          const uint32_t r = pnt_rng_hash32(uint32_t(((z * n + y) * n + x) * 3 + a));
          const float u = (float(idx[a]) + 0.25f + 0.5f * float(r >> 8) * 0x1p-24f) / float(n);
          p[a] = lo_[a] + u * (hi_[a] - lo_[a]);
        }
        h.add(extinction(p));
      }
}

const void *Medium::nanovdb_grid(float *scale) const {
  if (analytic_ || type_ != MediumType::Vdb) return nullptr;
  *scale = k_;
  return pnt_vdb_nanovdb_grid(vdb_);
}

const pnt_medium *Medium::vector_medium(float *scale) const {
  if (!analytic_ && type_ != MediumType::Cloud) return nullptr;
  *scale = k_;
  return &pm_;
}

float Medium::extinction_fn(void *user, const float p[3]) {
  return static_cast<const Medium *>(user)->extinction(p);
}

pnt_status Medium::oracle(const uint32_t res[3], std::vector<float> *out, bool *exact) const {
  const size_t cells = size_t(res[0]) * res[1] * res[2];
  out->assign(cells, 0.0f);
  *exact = true;
  if (type_ == MediumType::Vdb && !analytic_) {
    const pnt_status st = pnt_vdb_cell_maxima(vdb_, lo_, hi_, res, out->data());
    if (st != PNT_OK) return st;  // its message is the one to show
    for (float &v : *out) v *= k_;
    return PNT_OK;
  }
  if (type_ == MediumType::Homogeneous && !analytic_) {
    std::fill(out->begin(), out->end(), k_);
    return PNT_OK;
  }
  // Per cell, in parallel: pnt_media's box maximum (exact or a bound for
  // analytic media, an estimate for the cloud) or the grid samples.
  std::atomic<size_t> next{0};
  std::atomic<bool> all_exact{true};
  auto work = [&]() {
    for (size_t c; (c = next.fetch_add(1)) < cells;) {
      uint32_t ix = uint32_t(c % res[0]), iy = uint32_t((c / res[0]) % res[1]),
               iz = uint32_t(c / (size_t(res[0]) * res[1]));
      const uint32_t ijk[3] = {ix, iy, iz};
      float a[3], b[3];
      for (int k = 0; k < 3; ++k) {
        float s = (hi_[k] - lo_[k]) / float(res[k]);
        a[k] = lo_[k] + s * float(ijk[k]);
        b[k] = ijk[k] + 1 == res[k] ? hi_[k] : lo_[k] + s * float(ijk[k] + 1);
      }
      float m = 0;
      if (analytic_ || type_ == MediumType::Cloud) {
        pnt_medium_accuracy how = PNT_MEDIUM_EXACT;
        if (pnt_medium_box_max(&pm_, a, b, &m, &how) != PNT_OK) m = 0;
        if (how == PNT_MEDIUM_ESTIMATE) all_exact = false;
      } else {  // uniformgrid: samples that a point in the cell can read
        int i0[3], i1[3];
        bool empty = false;
        for (int k = 0; k < 3; ++k) {
          float w = ghi_[k] - glo_[k];
          i0[k] = std::max(0, int(std::floor((a[k] - glo_[k]) / w * float(n_[k]) - 0.5f)));
          i1[k] = std::min(n_[k] - 1, int(std::floor((b[k] - glo_[k]) / w * float(n_[k]) - 0.5f)) + 1);
          if (i0[k] > i1[k]) empty = true;
        }
        if (!empty)
          for (int z = i0[2]; z <= i1[2]; ++z)
            for (int y = i0[1]; y <= i1[1]; ++y)
              for (int x = i0[0]; x <= i1[0]; ++x)
                m = std::max(m, grid_[size_t(x) + size_t(n_[0]) * (size_t(y) + size_t(n_[1]) * size_t(z))]);
      }
      (*out)[c] = m * k_;
    }
  };
  unsigned n = std::max(1u, std::thread::hardware_concurrency());
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < n; ++t) pool.emplace_back(work);
  work();
  for (std::thread &t : pool) t.join();
  *exact = all_exact;
  return PNT_OK;
}

float Medium::max_extinction(bool *exact) const {
  *exact = true;
  if (type_ == MediumType::Vdb && !analytic_) return k_ * pnt_vdb_max_value(vdb_);
  if (type_ == MediumType::Homogeneous && !analytic_) return k_;
  if (type_ == MediumType::UniformGrid && !analytic_) {
    float m = 0;
    for (float v : grid_) m = std::max(m, v);
    return k_ * m;
  }
  float m = 0;
  pnt_medium_accuracy how = PNT_MEDIUM_EXACT;
  if (pnt_medium_box_max(&pm_, lo_, hi_, &m, &how) != PNT_OK) m = 0;
  *exact = how != PNT_MEDIUM_ESTIMATE;
  return k_ * m;
}

bool intersect_boundary(const Boundary &b, const Mat4 &object_from_render, Vec3 o, Vec3 d,
                        float *t0, float *t1) {
  // The object-space ray keeps the parameter t (affine map, d not normalised).
  Vec3 oo = object_from_render.point(o), od = object_from_render.vector(d);
  float a = 0, c = INFINITY;
  if (b.type == BoundaryType::Sphere) {
    double A = dot(od, od), B = 2.0 * dot(oo, od), C = double(dot(oo, oo)) - double(b.radius) * b.radius;
    double disc = B * B - 4 * A * C;
    if (!(A > 0) || disc <= 0) return false;
    double q = std::sqrt(disc);
    a = float((-B - q) / (2 * A));
    c = float((-B + q) / (2 * A));
  } else if (b.type == BoundaryType::Box) {
    for (int k = 0; k < 3; ++k) {
      if (od[k] == 0) {
        if (oo[k] < b.lo[k] || oo[k] > b.hi[k]) return false;
        continue;
      }
      float inv = 1.0f / od[k];
      float n = (b.lo[k] - oo[k]) * inv, f = (b.hi[k] - oo[k]) * inv;
      if (n > f) std::swap(n, f);
      a = std::max(a, n);
      c = std::min(c, f);
    }
    a = std::max(a, -INFINITY);
  } else {
    return false;
  }
  a = std::max(a, 0.0f);
  if (!(c > a)) return false;
  *t0 = a;
  *t1 = c;
  return true;
}

}  // namespace pntr
