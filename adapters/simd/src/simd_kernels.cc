// SPDX-License-Identifier: Apache-2.0
// simd_kernels.cc — the vectorised trackers, compiled once per Highway target
// (foreach_target.h re-includes this file) and picked at run time.
//
// Each lane follows one ray. The state of all lanes lives in small SoA
// arrays; every iteration of the main loop
//   1. walks the DDA for lanes that need a segment (masked; a lane whose ray
//      is done stores its result and takes the next ray of the batch),
//   2. draws one exponential step for every active lane,
//   3. evaluates the density (vector) for the lanes whose step stayed inside
//      their segment, clamps and records (rare exceeded lanes go one by one
//      to pnt_recorder_record) and updates the estimator;
// lanes whose step left the segment go back to 1. The formulas and the order
// in which random numbers are drawn are those of adapters/trackers.
#ifdef PNT_SIMD_HAVE_NANOVDB
// Outside the per-target namespace: compiled once, for the baseline CPU.
#include <nanovdb/NanoVDB.h>
#endif

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "simd_kernels.cc"
#include <hwy/foreach_target.h>  // IWYU pragma: keep

#include <hwy/highway.h>
#include <hwy/contrib/math/math-inl.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "simd_internal.h"

#include <pnt/pnt_kernel.h>

HWY_BEFORE_NAMESPACE();
namespace pnt_simd {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using DF = hn::ScalableTag<float>;
using DI = hn::RebindToSigned<DF>;
using DU = hn::RebindToUnsigned<DF>;
using VF = hn::Vec<DF>;
using VI = hn::Vec<DI>;
using VU = hn::Vec<DU>;
using MF = hn::Mask<DF>;

constexpr size_t kMaxLanes = HWY_MAX_BYTES / sizeof(float);

// ---- Random numbers: pnt_rng (pnt_trackers.h) lane by lane ---------------
// pnt_k_hash32 (pnt_kernel.h) lane by lane, from the header's constants.
HWY_INLINE VU Hash32(DU du, VU x) {
  x = hn::Xor(x, hn::ShiftRight<PNT_K_HASH_SHIFT1>(x));
  x = hn::Mul(x, hn::Set(du, PNT_K_HASH_MUL1));
  x = hn::Xor(x, hn::ShiftRight<PNT_K_HASH_SHIFT2>(x));
  x = hn::Mul(x, hn::Set(du, PNT_K_HASH_MUL2));
  x = hn::Xor(x, hn::ShiftRight<PNT_K_HASH_SHIFT3>(x));
  x = hn::Mul(x, hn::Set(du, PNT_K_HASH_MUL3));
  x = hn::Xor(x, hn::ShiftRight<PNT_K_HASH_SHIFT4>(x));
  return x;
}

// u_i = H(H(i ^ key0) ^ key1) as a float in [0,1); counter advances in the
// lanes of `m` only.
HWY_INLINE VF NextFloat(DF df, MF m, uint32_t *key0, uint32_t *key1,
                        uint32_t *counter) {
  const DU du;
  const DI di;
  const VU ctr = hn::Load(du, counter);
  VU x = Hash32(du, hn::Xor(ctr, hn::Load(du, key0)));
  x = Hash32(du, hn::Xor(x, hn::Load(du, key1)));
  const auto mu = hn::RebindMask(du, m);
  hn::Store(hn::IfThenElse(mu, hn::Add(ctr, hn::Set(du, 1u)), ctr), du, counter);
  const VF f = hn::ConvertTo(df, hn::BitCast(di, hn::ShiftRight<PNT_K_FLOAT_BITS_SHIFT>(x)));
  return hn::Mul(f, hn::Set(df, PNT_K_FLOAT_SCALE));
}

// t + dt, strictly greater than t (pnt_tr_advance): nextafterf(t, +inf).
HWY_INLINE VF Advance(DF df, VF t, VF dt) {
  const DI di;
  const VF next = hn::Add(t, dt);
  const VI bits = hn::BitCast(di, t);
  // t > 0: bits + 1; t < 0: bits - 1; t == +-0: the smallest denormal.
  VI up = hn::IfThenElse(hn::RebindMask(di, hn::Gt(t, hn::Zero(df))),
                         hn::Add(bits, hn::Set(di, 1)), hn::Sub(bits, hn::Set(di, 1)));
  up = hn::IfThenElse(hn::RebindMask(di, hn::Eq(t, hn::Zero(df))), hn::Set(di, 1), up);
  return hn::IfThenElse(hn::Gt(next, t), next, hn::BitCast(df, up));
}

// ---- Densities: pnt_medium_density (pnt_media.h) lane by lane ------------
HWY_INLINE VF Lerp(VF a, VF b, VF t) { return hn::Add(a, hn::Mul(t, hn::Sub(b, a))); }

HWY_INLINE VF Fade(DF df, VF f) {
  const VF inner = hn::Add(hn::Mul(f, hn::Sub(hn::Mul(f, hn::Set(df, 6.0f)),
                                               hn::Set(df, 15.0f))),
                           hn::Set(df, 10.0f));
  return hn::Mul(hn::Mul(hn::Mul(f, f), f), inner);
}

// One gradient component from its +1 / -1 bit masks over h & 15.
HWY_INLINE VF GradComponent(DF df, VU h15, uint16_t pos, uint16_t neg) {
  const DU du;
  const DI di;
  const VU one = hn::Set(du, 1u);
  const VU p = hn::And(hn::Set(du, pos) >> h15, one);
  const VU n = hn::And(hn::Set(du, neg) >> h15, one);
  return hn::ConvertTo(df, hn::Sub(hn::BitCast(di, p), hn::BitCast(di, n)));
}

HWY_INLINE VF Noise(DF df, VF qx, VF qy, VF qz, uint32_t seed) {
  const DI di;
  const DU du;
  const VF flx = hn::Floor(qx), fly = hn::Floor(qy), flz = hn::Floor(qz);
  // The lattice index clamped to +-2^30 like pnt_k_lattice_floor (huge
  // frequencies: the same cells as the scalar noise, no overflow).
  const VF lim = hn::Set(df, 1073741824.0f), nlim = hn::Neg(lim);
  const VI ix = hn::ConvertTo(di, hn::Min(hn::Max(flx, nlim), lim));
  const VI iy = hn::ConvertTo(di, hn::Min(hn::Max(fly, nlim), lim));
  const VI iz = hn::ConvertTo(di, hn::Min(hn::Max(flz, nlim), lim));
  const VF fx = hn::Sub(qx, flx), fy = hn::Sub(qy, fly), fz = hn::Sub(qz, flz);
  const VF ux = Fade(df, fx), uy = Fade(df, fy), uz = Fade(df, fz);
  VF corner[8];
  for (int c = 0; c < 8; ++c) {
    const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
    const VU hx = hn::Mul(hn::BitCast(du, hn::Add(ix, hn::Set(di, dx))), hn::Set(du, PNT_K_LATTICE_X));
    const VU hy = hn::Mul(hn::BitCast(du, hn::Add(iy, hn::Set(di, dy))), hn::Set(du, PNT_K_LATTICE_Y));
    const VU hz = hn::Mul(hn::BitCast(du, hn::Add(iz, hn::Set(di, dz))), hn::Set(du, PNT_K_LATTICE_Z));
    const VU h = hn::Xor(hn::Xor(hn::Xor(hx, hy), hz), hn::Set(du, seed));
    const VU h15 = hn::And(Hash32(du, h), hn::Set(du, 15u));
    const VF gx = GradComponent(df, h15, PNT_K_GRAD_POS_X, PNT_K_GRAD_NEG_X);
    const VF gy = GradComponent(df, h15, PNT_K_GRAD_POS_Y, PNT_K_GRAD_NEG_Y);
    const VF gz = GradComponent(df, h15, PNT_K_GRAD_POS_Z, PNT_K_GRAD_NEG_Z);
    const VF ax = hn::Sub(fx, hn::Set(df, (float)dx));
    const VF ay = hn::Sub(fy, hn::Set(df, (float)dy));
    const VF az = hn::Sub(fz, hn::Set(df, (float)dz));
    corner[c] = hn::Add(hn::Add(hn::Mul(gx, ax), hn::Mul(gy, ay)), hn::Mul(gz, az));
  }
  const VF x00 = Lerp(corner[0], corner[1], ux), x10 = Lerp(corner[2], corner[3], ux);
  const VF x01 = Lerp(corner[4], corner[5], ux), x11 = Lerp(corner[6], corner[7], ux);
  return Lerp(Lerp(x00, x10, uy), Lerp(x01, x11, uy), uz);
}

template <int kKind>
HWY_INLINE VF Density(DF df, const pnt_medium &m, VF px, VF py, VF pz) {
  const DI di;
  const VF zero = hn::Zero(df);
  VF v = zero;
  if (kKind == PNT_MEDIUM_CONSTANT) {
    v = hn::Set(df, m.constant);
  } else if (kKind == PNT_MEDIUM_RAMP) {
    v = hn::Set(df, m.ramp_base);
    v = hn::Add(v, hn::Mul(hn::Set(df, m.ramp_gradient[0]), hn::Sub(px, hn::Set(df, m.box_min[0]))));
    v = hn::Add(v, hn::Mul(hn::Set(df, m.ramp_gradient[1]), hn::Sub(py, hn::Set(df, m.box_min[1]))));
    v = hn::Add(v, hn::Mul(hn::Set(df, m.ramp_gradient[2]), hn::Sub(pz, hn::Set(df, m.box_min[2]))));
    v = hn::IfThenElseZero(hn::Gt(v, zero), v);
  } else if (kKind == PNT_MEDIUM_GAUSSIANS) {
    for (uint32_t j = 0; j < m.gaussian_count; ++j) {
      const pnt_gaussian &g = m.gaussians[j];
      const VF x = hn::Sub(px, hn::Set(df, g.center[0]));
      const VF y = hn::Sub(py, hn::Set(df, g.center[1]));
      const VF z = hn::Sub(pz, hn::Set(df, g.center[2]));
      const VF r2 = hn::Add(hn::Add(hn::Mul(x, x), hn::Mul(y, y)), hn::Mul(z, z));
      const VF e = hn::Div(hn::Neg(r2), hn::Set(df, 2.0f * g.sigma * g.sigma));
      v = hn::Add(v, hn::Mul(hn::Set(df, g.amplitude), hn::Exp(df, e)));
    }
  } else if (kKind == PNT_MEDIUM_SINE) {
    VF phase = hn::Set(df, m.sine_phase);
    phase = hn::Add(phase, hn::Mul(hn::Set(df, m.sine_wavevector[0]), px));
    phase = hn::Add(phase, hn::Mul(hn::Set(df, m.sine_wavevector[1]), py));
    phase = hn::Add(phase, hn::Mul(hn::Set(df, m.sine_wavevector[2]), pz));
    v = hn::Add(hn::Set(df, m.sine_mean), hn::Mul(hn::Set(df, m.sine_amplitude), hn::Sin(df, phase)));
    v = hn::IfThenElseZero(hn::Gt(v, zero), v);
  } else if (kKind == PNT_MEDIUM_VOXELS) {
    const VF p[3] = {px, py, pz};
    VI idx[3];
    VF f[3];
    for (int k = 0; k < 3; ++k) {
      const float scale = (float)(m.voxel_res[k] - 1u);
      const VF g = hn::Mul(hn::Div(hn::Sub(p[k], hn::Set(df, m.box_min[k])),
                                   hn::Set(df, m.box_max[k] - m.box_min[k])),
                           hn::Set(df, scale));
      VF fl = hn::Floor(g);
      fl = hn::Max(fl, zero);
      fl = hn::Min(fl, hn::Set(df, (float)(m.voxel_res[k] - 2u)));
      idx[k] = hn::ConvertTo(di, fl);
      f[k] = hn::Sub(g, fl);
    }
    const int32_t sy = (int32_t)m.voxel_res[0];
    const int32_t sz = (int32_t)(m.voxel_res[0] * m.voxel_res[1]);
    const VI b = hn::Add(hn::Add(idx[0], hn::Mul(idx[1], hn::Set(di, sy))),
                         hn::Mul(idx[2], hn::Set(di, sz)));
    const float *vox = m.voxels;
    auto at = [&](int32_t off) { return hn::GatherIndex(df, vox, hn::Add(b, hn::Set(di, off))); };
    const VF x00 = Lerp(at(0), at(1), f[0]);
    const VF x10 = Lerp(at(sy), at(sy + 1), f[0]);
    const VF x01 = Lerp(at(sz), at(sz + 1), f[0]);
    const VF x11 = Lerp(at(sz + sy), at(sz + sy + 1), f[0]);
    v = Lerp(Lerp(x00, x10, f[1]), Lerp(x01, x11, f[1]), f[2]);
  } else if (kKind == PNT_MEDIUM_CLOUD) {
    const VF p[3] = {px, py, pz};
    VF e = hn::Set(df, 1.0f), q[3];
    for (int k = 0; k < 3; ++k) {
      const float size = m.box_max[k] - m.box_min[k];
      const float center = 0.5f * (m.box_min[k] + m.box_max[k]);
      const VF r = hn::Div(hn::Mul(hn::Set(df, 2.0f), hn::Sub(p[k], hn::Set(df, center))),
                           hn::Set(df, size));
      e = hn::Sub(e, hn::Mul(r, r));
      q[k] = hn::Mul(hn::Set(df, m.cloud_frequency), hn::Sub(p[k], hn::Set(df, m.box_min[k])));
    }
    VF fbm = zero;
    float amplitude = 1.0f;
    const VF two = hn::Set(df, 2.0f);
    for (uint32_t o = 0; o < m.cloud_octaves; ++o) {
      fbm = hn::Add(fbm, hn::Mul(hn::Set(df, amplitude), Noise(df, q[0], q[1], q[2], m.cloud_seed + o)));
      amplitude *= 0.5f;
      q[0] = hn::Mul(q[0], two);
      q[1] = hn::Mul(q[1], two);
      q[2] = hn::Mul(q[2], two);
    }
    const VF d = hn::Add(hn::Sub(e, hn::Set(df, m.cloud_threshold)),
                         hn::Mul(hn::Set(df, m.cloud_noise_amplitude), fbm));
    v = hn::IfThenElseZero(hn::Gt(d, zero), hn::Mul(hn::Set(df, m.cloud_scale), d));
  }
  // 0 outside the closed support box (NaN points too).
  const MF inside = hn::And(
      hn::And(hn::And(hn::Ge(px, hn::Set(df, m.box_min[0])), hn::Le(px, hn::Set(df, m.box_max[0]))),
              hn::And(hn::Ge(py, hn::Set(df, m.box_min[1])), hn::Le(py, hn::Set(df, m.box_max[1])))),
      hn::And(hn::Ge(pz, hn::Set(df, m.box_min[2])), hn::Le(pz, hn::Set(df, m.box_max[2]))));
  return hn::IfThenElseZero(inside, v);
}

// pnt_simd_medium_density for this target: the packet in vectors of
// Lanes(df), the tail through a padded copy.
template <int kKind>
HWY_NOINLINE void MediumPacket(DF df, const pnt_medium &m, const pnt_density_packet &p) {
  const size_t n = hn::Lanes(df), width = p.width;
  size_t i = 0;
  for (; i + n <= width; i += n) {
    const VF v = Density<kKind>(df, m, hn::LoadU(df, p.x + i), hn::LoadU(df, p.y + i),
                                hn::LoadU(df, p.z + i));
    hn::StoreU(v, df, p.density + i);
  }
  if (i == width) return;
  alignas(64) float x[kMaxLanes] = {0}, y[kMaxLanes] = {0}, z[kMaxLanes] = {0}, d[kMaxLanes];
  for (size_t k = i; k < width; ++k) {
    x[k - i] = p.x[k];
    y[k - i] = p.y[k];
    z[k - i] = p.z[k];
  }
  hn::Store(Density<kKind>(df, m, hn::Load(df, x), hn::Load(df, y), hn::Load(df, z)), df, d);
  for (size_t k = i; k < width; ++k) p.density[k] = d[k - i];
}

void MediumDensityImpl(const pnt_density_packet *packet) {
  const DF df;
  const pnt_medium &m = *static_cast<const pnt_medium *>(packet->user);
  switch (m.kind) {
    case PNT_MEDIUM_CONSTANT: MediumPacket<PNT_MEDIUM_CONSTANT>(df, m, *packet); break;
    case PNT_MEDIUM_RAMP: MediumPacket<PNT_MEDIUM_RAMP>(df, m, *packet); break;
    case PNT_MEDIUM_GAUSSIANS: MediumPacket<PNT_MEDIUM_GAUSSIANS>(df, m, *packet); break;
    case PNT_MEDIUM_SINE: MediumPacket<PNT_MEDIUM_SINE>(df, m, *packet); break;
    case PNT_MEDIUM_VOXELS: MediumPacket<PNT_MEDIUM_VOXELS>(df, m, *packet); break;
    case PNT_MEDIUM_CLOUD: MediumPacket<PNT_MEDIUM_CLOUD>(df, m, *packet); break;
  }
}

#ifdef PNT_SIMD_HAVE_NANOVDB
using NanoAccessor = nanovdb::DefaultReadAccessor<float>;

// pnt_vdb_density() (adapters/vdb) lane by lane: world -> index with the
// grid's float map as NanoVDB's matMult does it (fmaf nesting), the 8
// stencil voxels through each lane's ReadAccessor (scalar gathers: a tree
// walk, cached per lane), NanoVDB's trilinear lerps (z, then y, then x)
// and max(0, .). Only the lanes of `want` look anything up.
HWY_NOINLINE VF NanoDensity(DF df, const nanovdb::NanoGrid<float> &grid, NanoAccessor *acc,
                            size_t lanes, MF want, VF px, VF py, VF pz) {
  const DI di;
  const nanovdb::Map &map = grid.map();
  const VF sx = hn::Sub(px, hn::Set(df, map.mVecF[0]));
  const VF sy = hn::Sub(py, hn::Set(df, map.mVecF[1]));
  const VF sz = hn::Sub(pz, hn::Set(df, map.mVecF[2]));
  const float *m = map.mInvMatF;
  VF ip[3];
  for (int r = 0; r < 3; ++r)
    ip[r] = hn::MulAdd(sx, hn::Set(df, m[3 * r]),
                       hn::MulAdd(sy, hn::Set(df, m[3 * r + 1]), hn::Mul(sz, hn::Set(df, m[3 * r + 2]))));
  alignas(64) int32_t ijk[3][kMaxLanes];
  alignas(64) int32_t flags[kMaxLanes];
  VF w[3];
  for (int r = 0; r < 3; ++r) {
    const VF fl = hn::Floor(ip[r]);
    w[r] = hn::Sub(ip[r], fl);
    hn::Store(hn::ConvertTo(di, fl), di, ijk[r]);
  }
  hn::Store(hn::VecFromMask(di, hn::RebindMask(di, want)), di, flags);
  alignas(64) float v[8][kMaxLanes]; // index 4 i + 2 j + k of v[i][j][k]
  for (size_t l = 0; l < lanes; ++l) {
    if (!flags[l]) {
      for (int c = 0; c < 8; ++c) v[c][l] = 0.0f;
      continue;
    }
    const int32_t i = ijk[0][l], j = ijk[1][l], k = ijk[2][l];
    NanoAccessor &a = acc[l];
    v[0][l] = a.getValue(nanovdb::Coord(i, j, k));
    v[1][l] = a.getValue(nanovdb::Coord(i, j, k + 1));
    v[3][l] = a.getValue(nanovdb::Coord(i, j + 1, k + 1));
    v[2][l] = a.getValue(nanovdb::Coord(i, j + 1, k));
    v[4][l] = a.getValue(nanovdb::Coord(i + 1, j, k));
    v[5][l] = a.getValue(nanovdb::Coord(i + 1, j, k + 1));
    v[7][l] = a.getValue(nanovdb::Coord(i + 1, j + 1, k + 1));
    v[6][l] = a.getValue(nanovdb::Coord(i + 1, j + 1, k));
  }
  auto V = [&](int c) { return hn::Load(df, v[c]); };
  const VF x0 = Lerp(Lerp(V(0), V(1), w[2]), Lerp(V(2), V(3), w[2]), w[1]);
  const VF x1 = Lerp(Lerp(V(4), V(5), w[2]), Lerp(V(6), V(7), w[2]), w[1]);
  const VF d = Lerp(x0, x1, w[0]);
  return hn::IfThenElseZero(hn::Gt(d, hn::Zero(df)), d);
}

// The NanoVDB grid as a packet density: user is a NanoUser (the grid and
// one accessor per lane); width is Lanes(df) (only the kernel calls it).
struct NanoUser {
  const nanovdb::NanoGrid<float> *grid;
  NanoAccessor *acc;
};

void NanoPacket(const pnt_density_packet *p) {
  const DF df;
  const DI di;
  const NanoUser &u = *static_cast<const NanoUser *>(p->user);
  const MF want = hn::RebindMask(df, hn::Ne(hn::Load(di, p->valid), hn::Zero(di)));
  const VF d = NanoDensity(df, *u.grid, u.acc, p->width, want, hn::Load(df, p->x),
                           hn::Load(df, p->y), hn::Load(df, p->z));
  hn::Store(d, df, p->density);
}
#endif

// ---- Lane state ----------------------------------------------------------
struct alignas(64) LaneState {
  float ox[kMaxLanes], oy[kMaxLanes], oz[kMaxLanes];
  float dx[kMaxLanes], dy[kMaxLanes], dz[kMaxLanes];
  float inv[3][kMaxLanes];
  int32_t step[3][kMaxLanes];
  int32_t cell[3][kMaxLanes];
  float next_t[3][kMaxLanes];
  float t_dda[kMaxLanes], t_end[kMaxLanes];
  float seg_t0[kMaxLanes], seg_t1[kMaxLanes], maj[kMaxLanes];
  int32_t seg_cell[kMaxLanes];
  int32_t unobs[kMaxLanes]; // -1: seg_cell is unobserved (pnt_grid_cell_unobserved)
  float t[kMaxLanes], w[kMaxLanes], mu_last[kMaxLanes], lambda[kMaxLanes];
  // Residual ratio tracking over the grid's learned control: the current
  // segment's control, floor and rate max(m - control, control - floor).
  float ctrl[kMaxLanes], flo[kMaxLanes], rate[kMaxLanes];
  int32_t have_mu[kMaxLanes];
  uint32_t key0[kMaxLanes], key1[kMaxLanes], counter[kMaxLanes];
  uint32_t probe_key0[kMaxLanes], probe_key1[kMaxLanes], probe_counter[kMaxLanes];
  int32_t ray[kMaxLanes];      // ray index, -1 idle
  int32_t need_seg[kMaxLanes]; // -1: walk the DDA before the next step
  int32_t dda_done[kMaxLanes]; // -1: the DDA has no more segments
  int32_t pending[kMaxLanes];  // -1: a tentative point waits for its density
  float work[kMaxLanes];       // sum of m (t1 - t0): the expected step count
  // The bias indicator (pnt_tracker_counts.path_length), per ray in ray
  // parameter units: the walked segments and their part at the initial
  // majorant; the current segment is added when the lane leaves it.
  float path[kMaxLanes], initial_path[kMaxLanes];
  int32_t have_cur[kMaxLanes]; // -1: seg_* is a segment still being walked
};

struct Runner {
  Job &job;
  LaneState &s;
  size_t lanes;
  pnt_packet_density density; // the one density source
  size_t next_ray = 0;
  uint64_t evaluations = 0, exceeded = 0, invalid = 0, segments = 0, clamps = 0;
  uint64_t probes = 0, probe_exceeded = 0;
  double path_length = 0.0, initial_path_length = 0.0; // the indicator, world length
  bool over_budget = false; // a ray passed PNT_TRACKER_MAX_EXPECTED_STEPS

  // Stores lane i's result and loads the next ray (or idles the lane).
  // t_end: where the walk stopped inside its current segment (a collision
  // or a settled weight), as pnt_tr_finish; INFINITY: at the segment's end.
  void Finish(size_t i, float t_end = INFINITY) {
    const int32_t r = s.ray[i];
    if (r >= 0) {
      AddPath(i, t_end);
      pnt_rng &rng = job.rngs[r];
      rng.counter = s.counter[i];
      if (job.task == kTransmittance) {
        job.estimates[r] = s.w[i];
      }
    }
    Load(i);
  }

  // Lane i's walked path into the totals, exactly as pnt_tr_finish: the
  // current segment up to t_end, then the ray's sum times |direction|.
  void AddPath(size_t i, float t_end) {
    if (s.have_cur[i]) {
      const float end = t_end < s.seg_t1[i] ? t_end : s.seg_t1[i];
      const float len = end > s.seg_t0[i] ? end - s.seg_t0[i] : 0.0f;
      s.path[i] += len;
      if (s.unobs[i]) s.initial_path[i] += len;
      s.have_cur[i] = 0;
    }
    const double dx = s.dx[i], dy = s.dy[i], dz = s.dz[i];
    const double scale = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double path = (double)s.path[i] * scale, initial = (double)s.initial_path[i] * scale;
    path_length += path;
    initial_path_length += initial;
    if (job.ray_path) job.ray_path[s.ray[i]] = path;
    if (job.ray_initial_path) job.ray_initial_path[s.ray[i]] = initial;
  }

  // The lanes of `want` leave their current segment at its end: its length
  // joins their path (pnt_tr_next_segment's bookkeeping, vectorised).
  HWY_INLINE void CloseSegments(DF df, MF want) {
    const DI di;
    const MF open = hn::And(want, hn::RebindMask(df, hn::Ne(hn::Load(di, s.have_cur), hn::Zero(di))));
    if (hn::AllFalse(df, open)) return;
    const VF len = hn::IfThenElseZero(open, hn::Sub(hn::Load(df, s.seg_t1), hn::Load(df, s.seg_t0)));
    const MF initial = hn::And(open, hn::RebindMask(df, hn::Ne(hn::Load(di, s.unobs), hn::Zero(di))));
    hn::Store(hn::Add(hn::Load(df, s.path), len), df, s.path);
    hn::Store(hn::Add(hn::Load(df, s.initial_path), hn::IfThenElseZero(initial, len)), df,
              s.initial_path);
    hn::Store(hn::IfThenElseZero(hn::Not(hn::RebindMask(di, open)), hn::Load(di, s.have_cur)), di,
              s.have_cur);
  }

  void Load(size_t i) {
    s.ray[i] = -1;
    s.need_seg[i] = 0;
    s.dda_done[i] = -1;
    s.pending[i] = 0;
    while (next_ray < job.rays->count) {
      const size_t r = next_ray++;
      if (!job.valid[r]) continue;
      const pnt_ray_batch &b = *job.rays;
      const float *o = b.origins + 3 * r, *d = b.directions + 3 * r;
      const float tmin = b.t_min ? b.t_min[r] : 0.0f;
      const float tmax = b.t_max ? b.t_max[r] : INFINITY;
      if (job.task == kTransmittance) {
        job.estimates[r] = 1.0f;
      } else {
        std::memset(&job.collisions[r], 0, sizeof(pnt_collision));
        job.collisions[r].t = tmax;
        job.collisions[r].weight = 1.0f;
      }
      RayStart st;
      if (!StartRay(job.grid, o, d, tmin, tmax, &st)) continue; // no segment
      s.ray[i] = (int32_t)r;
      s.ox[i] = o[0]; s.oy[i] = o[1]; s.oz[i] = o[2];
      s.dx[i] = d[0]; s.dy[i] = d[1]; s.dz[i] = d[2];
      for (int a = 0; a < 3; ++a) {
        s.inv[a][i] = st.inv_dir[a];
        s.step[a][i] = st.step[a];
        s.cell[a][i] = st.cell[a];
        s.next_t[a][i] = st.next_t[a];
      }
      s.t_dda[i] = st.t0;
      s.t_end[i] = st.t1;
      s.w[i] = 1.0f;
      s.have_mu[i] = 0;
      s.mu_last[i] = 0.0f;
      s.t[i] = st.t0;
      s.key0[i] = job.rngs[r].key0;
      s.key1[i] = job.rngs[r].key1;
      s.counter[i] = job.rngs[r].counter;
      if (job.probe_probability > 0.0f) {
        pnt_rng probe;
        pnt_tracker_probe_rng(&job.rngs[r], &probe);
        s.probe_key0[i] = probe.key0;
        s.probe_key1[i] = probe.key1;
        s.probe_counter[i] = probe.counter;
      }
      s.need_seg[i] = -1;
      s.dda_done[i] = 0;
      s.work[i] = 0.0f;
      s.path[i] = s.initial_path[i] = 0.0f;
      s.have_cur[i] = 0;
      return;
    }
  }

  // Walks the DDA one cell for the lanes in `want`; returns the lanes that
  // got a segment.
  HWY_INLINE MF DdaStep(DF df, MF want) {
    const DI di;
    const VF nt0 = hn::Load(df, s.next_t[0]), nt1 = hn::Load(df, s.next_t[1]),
             nt2 = hn::Load(df, s.next_t[2]);
    const MF m1 = hn::Lt(nt1, nt0);
    const VF best01 = hn::IfThenElse(m1, nt1, nt0);
    const MF m2 = hn::Lt(nt2, best01);
    const VF crossing = hn::IfThenElse(m2, nt2, best01);
    const MF ax1 = hn::AndNot(m2, m1), ax2 = m2;
    const MF ax0 = hn::Not(hn::Or(ax1, ax2));
    const VF t_end = hn::Load(df, s.t_end), t_dda = hn::Load(df, s.t_dda);
    const VF t_next = hn::Min(crossing, t_end);
    VI c[3] = {hn::Load(di, s.cell[0]), hn::Load(di, s.cell[1]), hn::Load(di, s.cell[2])};
    const VI cell = hn::Add(c[0], hn::Mul(hn::Set(di, job.grid.res[0]),
                                          hn::Add(c[1], hn::Mul(hn::Set(di, job.grid.res[1]), c[2]))));
    const MF emitted = hn::And(want, hn::Gt(t_next, t_dda));
    // Segment fields for the emitted lanes.
    const VI safe_cell = hn::IfThenElseZero(hn::RebindMask(di, want), cell);
    const VF maj = hn::GatherIndex(df, job.grid.majorants, safe_cell);
    hn::Store(hn::IfThenElse(emitted, t_dda, hn::Load(df, s.seg_t0)), df, s.seg_t0);
    hn::Store(hn::IfThenElse(emitted, t_next, hn::Load(df, s.seg_t1)), df, s.seg_t1);
    hn::Store(hn::IfThenElse(emitted, maj, hn::Load(df, s.maj)), df, s.maj);
    hn::Store(hn::IfThenElse(hn::RebindMask(di, emitted), cell, hn::Load(di, s.seg_cell)), di, s.seg_cell);
    // Advance the walk.
    const MF ends = hn::And(want, hn::Ge(crossing, t_end));
    const MF moves = hn::AndNot(ends, want);
    const MF axis[3] = {ax0, ax1, ax2};
    MF out = ends;
    // Each lane moves along one axis: one gather of its next face position
    // from the concatenated face table (x, y, z faces), not one per axis.
    VI face_index = hn::Zero(di);
    VF o_sel = hn::Zero(df), inv_sel = hn::Zero(df);
    const VF o_axis[3] = {hn::Load(df, s.ox), hn::Load(df, s.oy), hn::Load(df, s.oz)};
    for (int a = 0; a < 3; ++a) {
      const MF ma = hn::And(moves, axis[a]);
      const auto mai = hn::RebindMask(di, ma);
      const VI st = hn::Load(di, s.step[a]);
      c[a] = hn::IfThenElse(mai, hn::Add(c[a], st), c[a]);
      const MF outside = hn::RebindMask(df, hn::Or(hn::Lt(c[a], hn::Zero(di)),
                                                   hn::Gt(c[a], hn::Set(di, job.grid.res[a] - 1))));
      out = hn::Or(out, hn::And(ma, outside));
      const VI face = hn::IfThenElse(hn::Gt(st, hn::Zero(di)), hn::Add(c[a], hn::Set(di, 1)), c[a]);
      const VI safe_face = hn::Min(hn::Max(face, hn::Zero(di)), hn::Set(di, job.grid.res[a]));
      face_index = hn::IfThenElse(mai, hn::Add(safe_face, hn::Set(di, job.grid.face_offset[a])),
                                  face_index);
      o_sel = hn::IfThenElse(ma, o_axis[a], o_sel);
      inv_sel = hn::IfThenElse(ma, hn::Load(df, s.inv[a]), inv_sel);
      hn::Store(c[a], di, s.cell[a]);
    }
    // Next crossing on the moved axis from the absolute face position.
    const VF fp = hn::GatherIndex(df, job.grid.all_faces, face_index);
    const VF nt = hn::Mul(hn::Sub(fp, o_sel), inv_sel);
    const VF old_nt[3] = {nt0, nt1, nt2};
    for (int a = 0; a < 3; ++a)
      hn::Store(hn::IfThenElse(hn::And(moves, axis[a]), nt, old_nt[a]), df, s.next_t[a]);
    hn::Store(hn::IfThenElse(want, hn::Max(t_dda, t_next), t_dda), df, s.t_dda);
    const VI done = hn::Load(di, s.dda_done);
    hn::Store(hn::Or(done, hn::VecFromMask(di, hn::RebindMask(di, out))), di, s.dda_done);
    return emitted;
  }

  // Discovery probes (pnt_tr_probe lane by lane) for the lanes of `got`
  // whose new segment is still at the initial majorant: the same probe
  // streams, points and records as the scalar tracker; the densities of all
  // probing lanes in one packet call.
  void Probe(DF df, MF got) {
    const DI di;
    const MF initial = hn::And(got, hn::RebindMask(df, hn::Ne(hn::Load(di, s.unobs), hn::Zero(di))));
    if (hn::AllFalse(df, initial)) return;
    alignas(64) int32_t want[kMaxLanes], valid[kMaxLanes];
    alignas(64) float x[kMaxLanes], y[kMaxLanes], z[kMaxLanes], d[kMaxLanes];
    hn::Store(hn::VecFromMask(di, hn::RebindMask(di, initial)), di, want);
    bool any = false;
    for (size_t i = 0; i < lanes; ++i) {
      valid[i] = 0;
      x[i] = y[i] = z[i] = d[i] = 0.0f;
      if (!want[i]) continue;
      pnt_rng pr{s.probe_key0[i], s.probe_key1[i], s.probe_counter[i]};
      const bool draw = !(job.probe_probability < 1.0f) ||
                        pnt_rng_next_float(&pr) < job.probe_probability;
      if (draw) {
        float t = s.seg_t0[i] + pnt_rng_next_float(&pr) * (s.seg_t1[i] - s.seg_t0[i]);
        if (!(t < s.seg_t1[i])) t = s.seg_t0[i];
        x[i] = s.ox[i] + t * s.dx[i];
        y[i] = s.oy[i] + t * s.dy[i];
        z[i] = s.oz[i] + t * s.dz[i];
        valid[i] = -1;
        any = true;
      }
      s.probe_counter[i] = pr.counter;
    }
    if (!any) return;
    const pnt_density_packet packet = {(unsigned)lanes, valid, x, y, z, d, density.user};
    density.evaluate(&packet);
    for (size_t i = 0; i < lanes; ++i) {
      if (!valid[i]) continue;
      const float raw = job.density_scale != 1.0f ? job.density_scale * d[i] : d[i];
      ++probes;
      if (!(raw >= 0.0f) || raw == INFINITY) ++invalid;
      else if (raw > s.maj[i]) ++probe_exceeded;
      pnt_recorder_record(job.recorder, (uint32_t)s.seg_cell[i], raw);
      if (job.observe) pnt_recorder_observe(job.recorder, (uint32_t)s.seg_cell[i], raw);
      // as pnt_tr_probe: a probe lowers floors too
      if (job.control_stats) pnt_recorder_record_control(job.recorder, (uint32_t)s.seg_cell[i], raw);
    }
  }

  // Passes each lane of `which` to one recorder entry point (pnt_recorder_
  // record, _observe or _record_control) with its cell and raw density.
  void RecordLanes(DF df, MF which, VF raw, void (*record)(pnt_recorder *, uint32_t, float)) {
    const DI di;
    alignas(64) float raw_l[kMaxLanes];
    alignas(64) int32_t on[kMaxLanes];
    hn::Store(raw, df, raw_l);
    hn::Store(hn::VecFromMask(di, hn::RebindMask(di, which)), di, on);
    for (size_t i = 0; i < lanes; ++i)
      if (on[i]) record(job.recorder, (uint32_t)s.seg_cell[i], raw_l[i]);
  }

  // Which lanes of `got` entered a cell that nothing has observed yet: the
  // grid's flags when it has them, else "majorant still initial".
  HWY_INLINE void MarkUnobserved(DF df, MF got) {
    const DI di;
    if (job.cell_flags) {
      alignas(64) int32_t g[kMaxLanes];
      hn::Store(hn::VecFromMask(di, hn::RebindMask(di, got)), di, g);
      for (size_t i = 0; i < lanes; ++i)
        if (g[i]) s.unobs[i] = (job.cell_flags[s.seg_cell[i]] & PNT_CELL_OBSERVED) ? 0 : -1;
      return;
    }
    const MF initial = hn::Eq(hn::Load(df, s.maj), hn::Set(df, job.initial_majorant));
    hn::Store(hn::IfThenElse(hn::RebindMask(di, got), hn::VecFromMask(di, hn::RebindMask(di, initial)),
                             hn::Load(di, s.unobs)),
              di, s.unobs);
  }

  // Gives every active lane a segment (or finishes its ray).
  void EnsureSegments(DF df) {
    const DI di;
    for (;;) {
      const MF want = hn::RebindMask(df, hn::Ne(hn::Load(di, s.need_seg), hn::Zero(di)));
      if (hn::AllFalse(df, want)) return;
      CloseSegments(df, want);
      // Lanes whose walk is over: their ray is finished.
      const MF over = hn::And(want, hn::RebindMask(df, hn::Ne(hn::Load(di, s.dda_done), hn::Zero(di))));
      if (!hn::AllFalse(df, over)) {
        for (size_t i = 0; i < lanes; ++i)
          if (s.need_seg[i] && s.dda_done[i]) Finish(i);
        continue;
      }
      const MF got = DdaStep(df, want);
      const size_t n_got = hn::CountTrue(df, got);
      if (n_got == 0) continue;
      segments += n_got;
      MarkUnobserved(df, got);
      if (job.probe_probability > 0.0f) Probe(df, got);
      const MF over_budget_lanes = AddWork(df, got);
      const auto goti = hn::RebindMask(di, got);
      hn::Store(hn::Or(hn::Load(di, s.have_cur), hn::VecFromMask(di, goti)), di, s.have_cur);
      hn::Store(hn::IfThenElseZero(hn::Not(goti), hn::Load(di, s.need_seg)), di, s.need_seg);
      const VF m = hn::Load(df, s.maj), t0 = hn::Load(df, s.seg_t0);
      hn::Store(hn::IfThenElse(got, t0, hn::Load(df, s.t)), df, s.t);
      if (job.estimator == PNT_ESTIMATOR_ADAPTIVE_RATIO && job.task == kTransmittance) {
        const VF f = hn::Set(df, job.adaptive_floor);
        const MF have = hn::RebindMask(df, hn::Ne(hn::Load(di, s.have_mu), hn::Zero(di)));
        const VF adapted = hn::Max(hn::Sub(m, hn::Load(df, s.mu_last)), hn::Mul(f, m));
        const VF lambda = hn::IfThenElse(have, adapted, m);
        hn::Store(hn::IfThenElse(got, lambda, hn::Load(df, s.lambda)), df, s.lambda);
      } else if (job.estimator == PNT_ESTIMATOR_RESIDUAL_RATIO && job.task == kTransmittance) {
        VF c = hn::Mul(hn::Set(df, PNT_K_RESIDUAL_CONTROL), m);
        if (job.learned_control) {
          // The cell's learned control and floor (pnt_grid_controls /
          // pnt_grid_floors), fixed for the pass, as the scalar tracker.
          const VI cell = hn::IfThenElseZero(hn::RebindMask(di, got), hn::Load(di, s.seg_cell));
          c = hn::GatherIndex(df, job.grid.controls, cell);
          const VF f = hn::GatherIndex(df, job.grid.floors, cell);
          const VF r = hn::Max(hn::Sub(m, c), hn::Sub(c, f));
          hn::Store(hn::IfThenElse(got, c, hn::Load(df, s.ctrl)), df, s.ctrl);
          hn::Store(hn::IfThenElse(got, f, hn::Load(df, s.flo)), df, s.flo);
          hn::Store(hn::IfThenElse(got, r, hn::Load(df, s.rate)), df, s.rate);
        }
        const VF len = hn::Sub(hn::Load(df, s.seg_t1), t0);
        const VF w = hn::Load(df, s.w);
        hn::Store(hn::IfThenElse(got, hn::Mul(w, hn::Exp(df, hn::Neg(hn::Mul(c, len)))), w), df, s.w);
      }
      if (!hn::AllFalse(df, over_budget_lanes)) StopOverBudget(df, over_budget_lanes);
    }
  }

  // The work bound of the scalar trackers (pnt_trackers.h): each lane sums
  // m (t1 - t0) over its segments; returns the lanes that passed
  // PNT_TRACKER_MAX_EXPECTED_STEPS with their new segment.
  HWY_INLINE MF AddWork(DF df, MF got) {
    const VF len = hn::Sub(hn::Load(df, s.seg_t1), hn::Load(df, s.seg_t0));
    const VF work = hn::Add(hn::Load(df, s.work), hn::Mul(hn::Load(df, s.maj), len));
    hn::Store(hn::IfThenElse(got, work, hn::Load(df, s.work)), df, s.work);
    const MF within = hn::Le(work, hn::Set(df, (float)PNT_TRACKER_MAX_EXPECTED_STEPS));
    return hn::AndNot(within, got); // NaN/Inf work counts as over
  }

  // Ends the rays of `over` like the scalar tracker: estimate 0, or escaped
  // with weight 0; the call then returns TOO_LARGE.
  void StopOverBudget(DF, MF over) {
    const DI di;
    alignas(64) int32_t flags[kMaxLanes];
    hn::Store(hn::VecFromMask(di, hn::RebindMask(di, over)), di, flags);
    for (size_t i = 0; i < lanes; ++i) {
      if (!flags[i] || s.ray[i] < 0) continue;
      s.w[i] = 0.0f;
      s.have_cur[i] = 0; // as pnt_tr_next_segment: the over-bound segment is not walked
      if (job.task == kFreeFlight) job.collisions[s.ray[i]].weight = 0.0f;
      over_budget = true;
      Finish(i);
    }
  }

  // One call of the density source for the lanes of `hit` (the others
  // read back as 0).
  HWY_INLINE VF PacketDensity(DF df, MF hit, VF px, VF py, VF pz) {
    const DI di;
    alignas(64) float x[kMaxLanes], y[kMaxLanes], z[kMaxLanes], d[kMaxLanes];
    alignas(64) int32_t valid[kMaxLanes];
    hn::Store(px, df, x);
    hn::Store(py, df, y);
    hn::Store(pz, df, z);
    hn::Store(hn::Zero(df), df, d);
    const auto hit_i = hn::RebindMask(di, hit);
    hn::Store(hn::VecFromMask(di, hit_i), di, valid);
    const pnt_density_packet packet = {(unsigned)lanes, valid, x, y, z, d, density.user};
    density.evaluate(&packet);
    VF v = hn::Load(df, d);
    if (job.density_scale != 1.0f) v = hn::Mul(hn::Set(df, job.density_scale), v);
    return hn::IfThenElseZero(hit, v);
  }

  // The density the estimator uses, as the scalar tracker: min(value, m)
  // unless FIXED; with the learned control also raised to the floor, where
  // CLAMPED raises every value (NaN/negative are 0 by then) and PROGRESSIVE
  // does as pnt_clamp_residual (invalid densities stay 0).
  HWY_INLINE VF ClampedDensity(DF df, VF value, VF m, MF nonneg) {
    if (job.mode == PNT_MAJORANT_FIXED) return value;
    const VF mu = hn::Min(value, m);
    if (!job.learned_control) return mu;
    const VF raised = hn::Max(mu, hn::Load(df, s.flo));
    return job.mode == PNT_MAJORANT_CLAMPED ? raised : hn::IfThenElse(nonneg, raised, mu);
  }


  // The density at the tentative points s.t of the lanes in `hit`: clamp,
  // record, update the estimator; lanes whose ray is settled finish.
  HWY_INLINE void Evaluate(DF df, MF hit) {
    const DI di;
    const pnt_transmittance_estimator est = job.estimator;
    const bool free_flight = job.task == kFreeFlight;
    const bool can_stop = !free_flight && est != PNT_ESTIMATOR_TRACK_LENGTH && !job.walk_on;
    alignas(64) int32_t flags[kMaxLanes];
    const VF m = hn::Load(df, s.maj);
    const VF next = hn::Load(df, s.t);
    VF w = hn::Load(df, s.w);
    const VF px = hn::Add(hn::Load(df, s.ox), hn::Mul(next, hn::Load(df, s.dx)));
    const VF py = hn::Add(hn::Load(df, s.oy), hn::Mul(next, hn::Load(df, s.dy)));
    const VF pz = hn::Add(hn::Load(df, s.oz), hn::Mul(next, hn::Load(df, s.dz)));
    const VF raw = PacketDensity(df, hit, px, py, pz);
    // Sanitise like pnt_tr_density: NaN/negative -> 0, +Inf -> majorant.
    const MF nonneg = hn::Ge(raw, hn::Zero(df)); // false for NaN
    const MF is_inf = hn::Eq(raw, hn::Set(df, INFINITY));
    const MF bad = hn::And(hit, hn::Or(hn::Not(nonneg), is_inf));
    VF value = hn::IfThenElseZero(nonneg, raw);
    value = hn::IfThenElse(is_inf, m, value);
    const MF exc = hn::And(hit, hn::Gt(value, m));
    const size_t n_hit = hn::CountTrue(df, hit);
    if (job.observe && n_hit) RecordLanes(df, hit, raw, pnt_recorder_observe);
    evaluations += n_hit;
    const bool any_odd = !hn::AllFalse(df, hn::Or(exc, bad));
    size_t n_exc = 0;
    if (any_odd) {
      n_exc = hn::CountTrue(df, exc);
      exceeded += n_exc;
      invalid += hn::CountTrue(df, bad);
    }
    const VF mu = ClampedDensity(df, value, m, nonneg);
    if (job.mode == PNT_MAJORANT_PROGRESSIVE && any_odd) {
      // Rare: exceeded/invalid lanes; the recorder keeps each cell's maximum.
      RecordLanes(df, hn::Or(exc, bad), raw, pnt_recorder_record);
      clamps += n_exc;
    }
    // A grid with a control: every evaluation goes into the cell's control
    // statistics (pnt_recorder_record_control skips invalid densities), as
    // pnt_clamp and pnt_clamp_residual do in the scalar tracker.
    if (job.control_stats && n_hit) RecordLanes(df, hit, raw, pnt_recorder_record_control);
    // Estimator updates for the lanes that hit a tentative point.
    MF stop = hn::FirstN(df, 0); // all false
    if (free_flight || est == PNT_ESTIMATOR_TRACK_LENGTH) {
      const VF u2 = NextFloat(df, hit, s.key0, s.key1, s.counter);
      const MF real = hn::And(hit, hn::Lt(hn::Mul(u2, m), mu));
      if (free_flight) {
        if (!hn::AllFalse(df, real)) {
          alignas(64) float mu_a[kMaxLanes], t_a[kMaxLanes];
          alignas(64) int32_t exc_a[kMaxLanes];
          hn::Store(mu, df, mu_a);
          hn::Store(next, df, t_a);
          hn::Store(hn::VecFromMask(di, hn::RebindMask(di, exc)), di, exc_a);
          hn::Store(hn::VecFromMask(di, hn::RebindMask(di, real)), di, flags);
          for (size_t i = 0; i < lanes; ++i) {
            if (!flags[i]) continue;
            pnt_collision &c = job.collisions[s.ray[i]];
            c.collided = 1;
            c.clamped = exc_a[i] != 0;
            c.t = t_a[i];
            c.point[0] = s.ox[i] + t_a[i] * s.dx[i];
            c.point[1] = s.oy[i] + t_a[i] * s.dy[i];
            c.point[2] = s.oz[i] + t_a[i] * s.dz[i];
            c.weight = 1.0f;
            c.density = mu_a[i];
            c.majorant = s.maj[i];
            c.cell = (uint32_t)s.seg_cell[i];
          }
        }
      } else {
        w = hn::IfThenElseZero(hn::Not(real), w);
      }
      stop = real;
    } else if (est == PNT_ESTIMATOR_RATIO) {
      w = hn::IfThenElse(hit, hn::Mul(w, hn::Sub(hn::Set(df, 1.0f), hn::Div(mu, m))), w);
    } else if (est == PNT_ESTIMATOR_RESIDUAL_RATIO) {
      VF c = hn::Mul(hn::Set(df, PNT_K_RESIDUAL_CONTROL), m);
      VF r = hn::Max(hn::Sub(m, c), c);
      if (job.learned_control) {
        c = hn::Load(df, s.ctrl);
        r = hn::Load(df, s.rate);
      }
      w = hn::IfThenElse(hit, hn::Mul(w, hn::Sub(hn::Set(df, 1.0f), hn::Div(hn::Sub(mu, c), r))), w);
    } else { // adaptive ratio
      const VF f = hn::Set(df, job.adaptive_floor);
      const VF lambda = hn::Load(df, s.lambda);
      w = hn::IfThenElse(hit, hn::Mul(w, hn::Div(hn::Sub(m, mu), lambda)), w);
      hn::Store(hn::IfThenElse(hit, mu, hn::Load(df, s.mu_last)), df, s.mu_last);
      hn::Store(hn::IfThenElse(hn::RebindMask(di, hit), hn::Set(di, 1), hn::Load(di, s.have_mu)), di, s.have_mu);
      hn::Store(hn::IfThenElse(hit, hn::Max(hn::Sub(m, mu), hn::Mul(f, m)), lambda), df, s.lambda);
    }
    if (can_stop) stop = hn::And(hit, hn::Eq(w, hn::Zero(df)));
    hn::Store(w, df, s.w);
    if (!hn::AllFalse(df, stop)) {
      hn::Store(hn::VecFromMask(di, hn::RebindMask(di, stop)), di, flags);
      for (size_t i = 0; i < lanes; ++i)
        if (flags[i]) Finish(i, s.t[i]);
    }
  }

  // The main loop. Every iteration each active lane draws one exponential
  // step in its segment; a lane whose step stays inside has a tentative
  // point, one whose step leaves walks the DDA before its next draw. Cheap
  // densities (a few loads) are evaluated in the same iteration for every
  // lane with a point, so a lane does useful work in every iteration.
  // Expensive ones (noise, exp, sin) wait (pending) until 3/4 of the active
  // lanes have a point, so they run on nearly full vectors.
  void Run() {
    const DF df;
    const DI di;
    for (size_t i = 0; i < lanes; ++i) Load(i);
    const pnt_transmittance_estimator est = job.estimator;
    const bool free_flight = job.task == kFreeFlight;
    const bool expensive = density.expensive != 0;
    for (;;) {
      EnsureSegments(df);
      const MF active = hn::RebindMask(df, hn::Gt(hn::Load(di, s.ray), hn::Set(di, -1)));
      if (hn::AllFalse(df, active)) break;
      MF stepping = active;
      if (expensive) {
        const MF pend = hn::RebindMask(df, hn::Ne(hn::Load(di, s.pending), hn::Zero(di)));
        stepping = hn::AndNot(pend, active);
        const size_t n_active = hn::CountTrue(df, active), n_pend = hn::CountTrue(df, pend);
        if (n_pend > 0 && (4 * n_pend >= 3 * n_active || hn::AllFalse(df, stepping))) {
          hn::Store(hn::Zero(di), di, s.pending);
          Evaluate(df, pend);
          continue;
        }
      }
      const VF m = hn::Load(df, s.maj);
      VF rate = m;
      if (!free_flight && est == PNT_ESTIMATOR_ADAPTIVE_RATIO) rate = hn::Load(df, s.lambda);
      MF drawing = stepping;
      if (!free_flight && est == PNT_ESTIMATOR_RESIDUAL_RATIO) {
        if (job.learned_control) {
          // Rate 0 (floor = control = m): the segment is exactly
          // exp(-c L); no draw, no point (the scalar tracker skips it).
          rate = hn::Load(df, s.rate);
          drawing = hn::And(stepping, hn::Gt(rate, hn::Zero(df)));
        } else {
          rate = hn::Mul(hn::Set(df, PNT_K_RESIDUAL_CONTROL), m);
        }
      }
      const VF u = NextFloat(df, drawing, s.key0, s.key1, s.counter);
      const VF dt = hn::Div(hn::Neg(hn::Log(df, hn::Sub(hn::Set(df, 1.0f), u))), rate);
      const VF t = hn::Load(df, s.t);
      const VF next = Advance(df, t, dt);
      const VF t1 = hn::Load(df, s.seg_t1);
      const MF hit = hn::And(drawing, hn::Lt(next, t1));
      const MF leave = hn::AndNot(hit, stepping);
      if (!free_flight && est == PNT_ESTIMATOR_ADAPTIVE_RATIO) {
        const VF w = hn::Load(df, s.w);
        const VF end = hn::IfThenElse(hit, next, t1);
        const VF factor = hn::Exp(df, hn::Neg(hn::Mul(hn::Sub(m, rate), hn::Sub(end, t))));
        hn::Store(hn::IfThenElse(stepping, hn::Mul(w, factor), w), df, s.w);
      }
      // Lanes that left their segment walk the DDA next.
      hn::Store(hn::Or(hn::Load(di, s.need_seg), hn::VecFromMask(di, hn::RebindMask(di, leave))), di, s.need_seg);
      hn::Store(hn::IfThenElse(hit, next, t), df, s.t);
      if (expensive) {
        hn::Store(hn::Or(hn::Load(di, s.pending), hn::VecFromMask(di, hn::RebindMask(di, hit))), di, s.pending);
      } else {
        if (!hn::AllFalse(df, hit)) Evaluate(df, hit);
      }
    }
  }
};

void FinishJob(Job *job, const Runner &runner);

void RunJobImpl(Job *job) {
  const DF df;
  LaneState state;
  std::memset(&state, 0, sizeof state);
  Runner runner{*job, state, hn::Lanes(df), job->density};
  // pnt's medium density: this target's code directly (no second dispatch).
  if (runner.density.evaluate == &pnt_simd_medium_density)
    runner.density.evaluate = &MediumDensityImpl;
#ifdef PNT_SIMD_HAVE_NANOVDB
  if (job->nanovdb) {
    const auto *grid = static_cast<const nanovdb::NanoGrid<float> *>(job->nanovdb);
    std::vector<NanoAccessor> acc(runner.lanes, grid->getAccessor());
    NanoUser user{grid, acc.data()};
    runner.density = {&NanoPacket, &user, 1};
    runner.Run();
    FinishJob(job, runner);
    return;
  }
#endif
  runner.Run();
  FinishJob(job, runner);
}

void FinishJob(Job *job, const Runner &runner) {
  job->over_budget = runner.over_budget ? 1 : 0;
  job->counts.evaluations = runner.evaluations + runner.probes;
  job->counts.probes = runner.probes;
  job->counts.probe_exceeded = runner.probe_exceeded;
  job->counts.exceeded = runner.exceeded;
  job->counts.invalid = runner.invalid;
  job->counts.segments = runner.segments;
  job->counts.path_length = runner.path_length;
  job->counts.initial_path_length = runner.initial_path_length;
  if (job->mode == PNT_MAJORANT_PROGRESSIVE) {
    pnt_recorder_add_counts(job->recorder, runner.evaluations, runner.clamps);
    if (runner.path_length > 0.0) // once per batch (the scalar tracker: per call)
      pnt_recorder_add_path(job->recorder, runner.path_length, runner.initial_path_length);
  }
}

size_t LanesImpl() { return hn::Lanes(DF()); }

}  // namespace HWY_NAMESPACE
}  // namespace pnt_simd
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace pnt_simd {
HWY_EXPORT(RunJobImpl);
HWY_EXPORT(LanesImpl);
HWY_EXPORT(MediumDensityImpl);

void RunJob(Job *job) { HWY_DYNAMIC_DISPATCH(RunJobImpl)(job); }
unsigned ChosenLanes() { return (unsigned)HWY_DYNAMIC_DISPATCH(LanesImpl)(); }
void MediumDensity(const pnt_density_packet *packet) {
  HWY_DYNAMIC_DISPATCH(MediumDensityImpl)(packet);
}
}  // namespace pnt_simd
#endif
