/* SPDX-License-Identifier: Apache-2.0 */
/* media_hard.c — the hard test set: features far smaller than a majorant
 * cell and far denser than pnt's initial majorant, where a grid learned
 * from few tentative points stays far from bounding for many passes. Built
 * from the exact kinds (VOXELS, GAUSSIANS), so every tracker adapter and
 * the exact optical depths work on them unchanged. */
#include "media_internal.h"

#include <math.h>
#include <string.h>

/* A thin dense shell: nodes within half a lattice spacing of the sphere
 * |p - (0.5, 0.5, 0.5)| = 0.3 hold 40, all others 0; trilinear
 * interpolation makes it a shell about two spacings (1/32) thick. */
static void fill_shell(float *v) {
  const uint32_t n = PNT_MEDIUM_HARD_SHELL_RES;
  const float h = 1.0f / (float)(n - 1u);
  for (uint32_t z = 0; z < n; ++z)
    for (uint32_t y = 0; y < n; ++y)
      for (uint32_t x = 0; x < n; ++x) {
        const float px = (float)x * h - 0.5f, py = (float)y * h - 0.5f, pz = (float)z * h - 0.5f;
        const float r = sqrtf(px * px + py * py + pz * pz);
        v[x + n * (y + n * z)] = fabsf(r - 0.3f) <= 0.5f * h ? 40.0f : 0.0f;
      }
}

/* Empty except a small dense core: a 3^3 block of nodes at 30 around node
 * (18, 14, 16) of a 33^3 lattice, so the density is exactly 0 outside the
 * cube [0.5, 0.625] x [0.375, 0.5] x [0.4375, 0.5625] (side 1/8; it straddles
 * the 8^3 cells' z = 0.5 face). */
static void fill_core(float *v) {
  const uint32_t n = PNT_MEDIUM_HARD_CORE_RES;
  for (uint32_t i = 0; i < n * n * n; ++i) v[i] = 0.0f;
  for (uint32_t z = 15; z <= 17; ++z)
    for (uint32_t y = 13; y <= 15; ++y)
      for (uint32_t x = 17; x <= 19; ++x) v[x + n * (y + n * z)] = 30.0f;
}

/* Narrow tall peaks (sigma 0.008, height 400: optical depth 8 through the
 * centre) on corners, edges and faces of the 8^3 and 16^3 cell lattices. */
static const pnt_gaussian hard_peaks[6] = {
    {{0.375f, 0.500f, 0.625f}, 0.008f, 400.0f},   /* corner of 8^3 cells   */
    {{0.625f, 0.375f, 0.500f}, 0.008f, 400.0f},   /* corner of 8^3 cells   */
    {{0.500f, 0.3125f, 0.4375f}, 0.008f, 400.0f}, /* face x = 0.5 (8^3)    */
    {{0.28125f, 0.750f, 0.250f}, 0.008f, 400.0f}, /* edge of 8^3 cells     */
    {{0.6875f, 0.6875f, 0.3125f}, 0.008f, 400.0f},/* corner of 16^3 cells  */
    {{0.250f, 0.34375f, 0.71875f}, 0.008f, 400.0f}/* face x = 0.25         */
};

pnt_status pnt_medium_hard(uint32_t index, pnt_medium *out, float *voxel_storage) {
  if (!out) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "out is NULL");
  memset(out, 0, sizeof *out);
  for (int k = 0; k < 3; ++k) {
    out->box_min[k] = 0.0f;
    out->box_max[k] = 1.0f;
  }
  if (index != 1 && index < PNT_MEDIUM_HARD_COUNT && !voxel_storage)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                          "the shell and core media need PNT_MEDIUM_HARD_VOXEL_COUNT floats");
  switch (index) {
  case 0:
    fill_shell(voxel_storage);
    out->kind = PNT_MEDIUM_VOXELS;
    out->voxels = voxel_storage;
    out->voxel_res[0] = out->voxel_res[1] = out->voxel_res[2] = PNT_MEDIUM_HARD_SHELL_RES;
    return PNT_OK;
  case 1:
    out->kind = PNT_MEDIUM_GAUSSIANS;
    out->gaussian_count = 6;
    memcpy(out->gaussians, hard_peaks, sizeof hard_peaks);
    return PNT_OK;
  case 2:
    fill_core(voxel_storage);
    out->kind = PNT_MEDIUM_VOXELS;
    out->voxels = voxel_storage;
    out->voxel_res[0] = out->voxel_res[1] = out->voxel_res[2] = PNT_MEDIUM_HARD_CORE_RES;
    return PNT_OK;
  }
  return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "hard medium index out of range");
}

const char *pnt_medium_hard_name(uint32_t index) {
  switch (index) {
  case 0: return "shell";
  case 1: return "peaks";
  case 2: return "core";
  }
  return "unknown";
}

void pnt_medium_hard_feature(uint32_t index, uint32_t k, float point[3]) {
  static const float core[3] = {18.0f / 32.0f, 14.0f / 32.0f, 16.0f / 32.0f};
  const uint32_t h = pnt_medium_hash32(k * 0x9e3779b9u + index);
  const float u = (float)(h >> 8) * 0x1p-24f, w = (float)(pnt_medium_hash32(h) >> 8) * 0x1p-24f;
  switch (index) {
  case 0: { /* a point of the shell sphere */
    const float z = 1.0f - 2.0f * u, s = sqrtf(fmaxf(0.0f, 1.0f - z * z)), a = 6.2831853f * w;
    point[0] = 0.5f + 0.3f * s * cosf(a);
    point[1] = 0.5f + 0.3f * s * sinf(a);
    point[2] = 0.5f + 0.3f * z;
    return;
  }
  case 1:
    memcpy(point, hard_peaks[k % 6u].center, sizeof(float) * 3);
    return;
  default:
    memcpy(point, core, sizeof core);
    return;
  }
}
