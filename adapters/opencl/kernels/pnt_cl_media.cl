/* SPDX-License-Identifier: Apache-2.0 */
/* pnt_cl_media.cl: the densities of pnt_media.h (adapters/media) on a
 * device, with the same formulas and operation order as pnt_medium_density.
 * Like a renderer's own density (pnt_cl_medium_create_source), it defines
 * the tracker's one density entry point
 *   float pnt_density(__global const uint *params, __global const float *data, float3 p)
 * here with params = the packed medium and data = its voxels. One program
 * per medium kind (PNT_CL_MEDIUM chooses the formula at build time).
 * The medium arrives as a packed uint array (layout in cl_tracker.c).
 * PNT_CL_MEDIUM_NANOVDB: a NanoVDB float grid (the `voxels` buffer holds
 * the grid's bytes) read with PNanoVDB.h, sampled like pnt_vdb_density()
 * of adapters/vdb. */
#define PNT_CL_MEDIUM_CONSTANT 0
#define PNT_CL_MEDIUM_RAMP 1
#define PNT_CL_MEDIUM_GAUSSIANS 2
#define PNT_CL_MEDIUM_SINE 3
#define PNT_CL_MEDIUM_VOXELS 4
#define PNT_CL_MEDIUM_CLOUD 5
#define PNT_CL_MEDIUM_NANOVDB 6

/* Packed layout offsets (must match pack_medium in cl_tracker.c). */
#define PM_BOX_MIN 0
#define PM_BOX_MAX 3
#define PM_CONSTANT 6
#define PM_RAMP_BASE 7
#define PM_RAMP_GRAD 8
#define PM_GAUSS_COUNT 11
#define PM_GAUSS 12 /* 16 x (center xyz, sigma, amplitude) */
#define PM_SINE_MEAN 92
#define PM_SINE_AMP 93
#define PM_SINE_K 94
#define PM_SINE_PHASE 97
#define PM_VOXEL_RES 98
#define PM_CLOUD_SCALE 101
#define PM_CLOUD_FREQ 102
#define PM_CLOUD_THRESHOLD 103
#define PM_CLOUD_NOISE 104
#define PM_CLOUD_OCTAVES 105
#define PM_CLOUD_SEED 106
#define PM_GRAD_POS 107 /* unused since the noise's gradients are in pnt_kernel.h */
#define PM_GRAD_NEG 110
#define PM_COUNT 113

#define PMF(i) as_float(pm[(i)])

/* Lerp and the cloud noise come from the kernel header (pnt_kernel.h). */
#define pnt_cl_lerp pnt_k_lerp

#if PNT_CL_MEDIUM == PNT_CL_MEDIUM_NANOVDB
/* The voxel at ijk (the background outside the tree). */
float pnt_cl_nanovdb_value(pnanovdb_buf_t buf, pnanovdb_readaccessor_t *acc, int i, int j,
                           int k) {
  pnanovdb_coord_t ijk;
  ijk.x = i;
  ijk.y = j;
  ijk.z = k;
  return pnanovdb_read_float(
      buf, pnanovdb_readaccessor_get_value_address(PNANOVDB_GRID_TYPE_FLOAT, buf, acc, &ijk));
}

/* pnt_vdb_density: world -> index with the grid's float map in NanoVDB's
 * fmaf nesting (nanovdb::matMult), trilinear with NanoVDB's lerp order
 * (z, then y, then x; a + w (b - a)), then max(0, .). */
float pnt_cl_nanovdb_density(__global const float *bytes, float3 p) {
  pnanovdb_buf_t buf;
  buf.data = (__global const uint *)bytes;
  pnanovdb_grid_handle_t grid;
  grid.address.byte_offset = 0;
  const pnanovdb_map_handle_t map = pnanovdb_grid_get_map(buf, grid);
  const float s0 = p.x - pnanovdb_map_get_vecf(buf, map, 0);
  const float s1 = p.y - pnanovdb_map_get_vecf(buf, map, 1);
  const float s2 = p.z - pnanovdb_map_get_vecf(buf, map, 2);
  float ip[3];
  for (uint r = 0; r < 3u; ++r)
    ip[r] = fma(s0, pnanovdb_map_get_invmatf(buf, map, 3u * r),
                fma(s1, pnanovdb_map_get_invmatf(buf, map, 3u * r + 1u),
                    s2 * pnanovdb_map_get_invmatf(buf, map, 3u * r + 2u)));
  const float fx = floor(ip[0]), fy = floor(ip[1]), fz = floor(ip[2]);
  const float wx = ip[0] - fx, wy = ip[1] - fy, wz = ip[2] - fz;
  const int i = (int)fx, j = (int)fy, k = (int)fz;
  const pnanovdb_tree_handle_t tree = pnanovdb_grid_get_tree(buf, grid);
  pnanovdb_readaccessor_t acc;
  pnanovdb_readaccessor_init(&acc, pnanovdb_tree_get_root(buf, tree));
  const float v000 = pnt_cl_nanovdb_value(buf, &acc, i, j, k);
  const float v001 = pnt_cl_nanovdb_value(buf, &acc, i, j, k + 1);
  const float v011 = pnt_cl_nanovdb_value(buf, &acc, i, j + 1, k + 1);
  const float v010 = pnt_cl_nanovdb_value(buf, &acc, i, j + 1, k);
  const float v100 = pnt_cl_nanovdb_value(buf, &acc, i + 1, j, k);
  const float v101 = pnt_cl_nanovdb_value(buf, &acc, i + 1, j, k + 1);
  const float v111 = pnt_cl_nanovdb_value(buf, &acc, i + 1, j + 1, k + 1);
  const float v110 = pnt_cl_nanovdb_value(buf, &acc, i + 1, j + 1, k);
  const float x0 = pnt_cl_lerp(pnt_cl_lerp(v000, v001, wz), pnt_cl_lerp(v010, v011, wz), wy);
  const float x1 = pnt_cl_lerp(pnt_cl_lerp(v100, v101, wz), pnt_cl_lerp(v110, v111, wz), wy);
  const float d = pnt_cl_lerp(x0, x1, wx);
  return d > 0.0f ? d : 0.0f;
}
#endif

float pnt_density(__global const uint *pm, __global const float *voxels, float3 p) {
#if PNT_CL_MEDIUM == PNT_CL_MEDIUM_NANOVDB
  return pnt_cl_nanovdb_density(voxels, p);
#else
  const float pa[3] = {p.x, p.y, p.z};
  for (int k = 0; k < 3; ++k)
    if (!(pa[k] >= PMF(PM_BOX_MIN + k) && pa[k] <= PMF(PM_BOX_MAX + k))) return 0.0f;
#endif
#if PNT_CL_MEDIUM == PNT_CL_MEDIUM_NANOVDB
#elif PNT_CL_MEDIUM == PNT_CL_MEDIUM_CONSTANT
  return PMF(PM_CONSTANT);
#elif PNT_CL_MEDIUM == PNT_CL_MEDIUM_RAMP
  float v = PMF(PM_RAMP_BASE);
  for (int k = 0; k < 3; ++k) v += PMF(PM_RAMP_GRAD + k) * (pa[k] - PMF(PM_BOX_MIN + k));
  return v > 0.0f ? v : 0.0f;
#elif PNT_CL_MEDIUM == PNT_CL_MEDIUM_GAUSSIANS
  float v = 0.0f;
  const uint n = pm[PM_GAUSS_COUNT];
  for (uint j = 0; j < n; ++j) {
    __global const uint *g = pm + PM_GAUSS + 5u * j;
    float r2 = 0.0f;
    for (int k = 0; k < 3; ++k) {
      const float x = pa[k] - as_float(g[k]);
      r2 += x * x;
    }
    const float s = as_float(g[3]);
    v += as_float(g[4]) * exp(-r2 / (2.0f * s * s));
  }
  return v;
#elif PNT_CL_MEDIUM == PNT_CL_MEDIUM_SINE
  float phase = PMF(PM_SINE_PHASE);
  for (int k = 0; k < 3; ++k) phase += PMF(PM_SINE_K + k) * pa[k];
  const float v = PMF(PM_SINE_MEAN) + PMF(PM_SINE_AMP) * sin(phase);
  return v > 0.0f ? v : 0.0f;
#elif PNT_CL_MEDIUM == PNT_CL_MEDIUM_VOXELS
  uint i[3];
  float f[3];
  for (int k = 0; k < 3; ++k) {
    const uint n = pm[PM_VOXEL_RES + k];
    const float g = (pa[k] - PMF(PM_BOX_MIN + k)) / (PMF(PM_BOX_MAX + k) - PMF(PM_BOX_MIN + k)) *
                    (float)(n - 1u);
    float fl = floor(g);
    if (fl < 0.0f) fl = 0.0f;
    if (fl > (float)(n - 2u)) fl = (float)(n - 2u);
    i[k] = (uint)fl;
    f[k] = g - fl;
  }
  const uint sy = pm[PM_VOXEL_RES], sz = pm[PM_VOXEL_RES] * pm[PM_VOXEL_RES + 1];
  const uint b = i[0] + sy * i[1] + sz * i[2];
  __global const float *v = voxels;
  const float x00 = pnt_cl_lerp(v[b], v[b + 1u], f[0]);
  const float x10 = pnt_cl_lerp(v[b + sy], v[b + sy + 1u], f[0]);
  const float x01 = pnt_cl_lerp(v[b + sz], v[b + sz + 1u], f[0]);
  const float x11 = pnt_cl_lerp(v[b + sz + sy], v[b + sz + sy + 1u], f[0]);
  return pnt_cl_lerp(pnt_cl_lerp(x00, x10, f[1]), pnt_cl_lerp(x01, x11, f[1]), f[2]);
#elif PNT_CL_MEDIUM == PNT_CL_MEDIUM_CLOUD
  float q[3], e = 1.0f;
  for (int k = 0; k < 3; ++k) {
    const float size = PMF(PM_BOX_MAX + k) - PMF(PM_BOX_MIN + k);
    const float center = 0.5f * (PMF(PM_BOX_MIN + k) + PMF(PM_BOX_MAX + k));
    const float r = 2.0f * (pa[k] - center) / size;
    e -= r * r;
    q[k] = PMF(PM_CLOUD_FREQ) * (pa[k] - PMF(PM_BOX_MIN + k));
  }
  float fbm = 0.0f, amplitude = 1.0f;
  const uint octaves = pm[PM_CLOUD_OCTAVES], seed = pm[PM_CLOUD_SEED];
  for (uint o = 0; o < octaves; ++o) {
    fbm += amplitude * pnt_k_noise(q[0], q[1], q[2], seed + o);
    amplitude *= 0.5f;
    q[0] *= 2.0f;
    q[1] *= 2.0f;
    q[2] *= 2.0f;
  }
  const float d = e - PMF(PM_CLOUD_THRESHOLD) + PMF(PM_CLOUD_NOISE) * fbm;
  return d > 0.0f ? PMF(PM_CLOUD_SCALE) * d : 0.0f;
#else
#error "PNT_CL_MEDIUM must name a medium kind"
#endif
}
