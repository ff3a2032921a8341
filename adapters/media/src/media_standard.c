/* SPDX-License-Identifier: Apache-2.0 */
/* media_standard.c — the standard test set: six media on the unit box whose
 * optical depths along a unit path are of order 1-4 and whose maxima are
 * far above pnt's default initial majorant 0.01. */
#include "media_internal.h"

#include <string.h>

/* Voxel node values: a smooth bump times hashed per-node roughness, so the
 * medium has sharp trilinear structure (unlike the other smooth media). */
static void fill_standard_voxels(float *v) {
  const uint32_t n = PNT_MEDIUM_STANDARD_VOXEL_RES;
  for (uint32_t z = 0; z < n; ++z)
    for (uint32_t y = 0; y < n; ++y)
      for (uint32_t x = 0; x < n; ++x) {
        const float px = (float)x / (float)(n - 1u) - 0.5f;
        const float py = (float)y / (float)(n - 1u) - 0.5f;
        const float pz = (float)z / (float)(n - 1u) - 0.5f;
        float bump = 1.0f - 3.0f * (px * px + py * py + pz * pz);
        if (bump < 0.0f) bump = 0.0f;
        const uint32_t h = pnt_medium_hash32(x + n * (y + n * z) + 0x5eed1234u);
        const float rough = (float)(h >> 8) * 0x1p-24f; /* [0, 1) */
        v[x + n * (y + n * z)] = 6.0f * bump * rough;
      }
}

pnt_status pnt_medium_standard(uint32_t index, pnt_medium *out, float *voxel_storage) {
  if (!out) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "out is NULL");
  memset(out, 0, sizeof *out);
  for (int k = 0; k < 3; ++k) {
    out->box_min[k] = 0.0f;
    out->box_max[k] = 1.0f;
  }
  switch (index) {
  case 0:
    out->kind = PNT_MEDIUM_CONSTANT;
    out->constant = 2.0f;
    return PNT_OK;
  case 1:
    out->kind = PNT_MEDIUM_RAMP;
    out->ramp_gradient[0] = 3.0f;
    out->ramp_gradient[1] = 1.0f;
    out->ramp_gradient[2] = -0.5f;
    out->ramp_base = 0.7f; /* >= 0.5 keeps the -0.5 z slope non-negative */
    return PNT_OK;
  case 2: {
    static const pnt_gaussian blobs[4] = {
        {{0.30f, 0.40f, 0.50f}, 0.10f, 6.0f},
        {{0.70f, 0.60f, 0.40f}, 0.15f, 3.0f},
        {{0.50f, 0.50f, 0.75f}, 0.06f, 9.0f},
        {{0.45f, 0.25f, 0.30f}, 0.20f, 1.5f}};
    out->kind = PNT_MEDIUM_GAUSSIANS;
    out->gaussian_count = 4;
    memcpy(out->gaussians, blobs, sizeof blobs);
    return PNT_OK;
  }
  case 3:
    out->kind = PNT_MEDIUM_SINE;
    out->sine_mean = 2.0f;
    out->sine_amplitude = 1.8f;
    out->sine_wavevector[0] = 11.0f;
    out->sine_wavevector[1] = 7.0f;
    out->sine_wavevector[2] = -4.0f;
    out->sine_phase = 0.3f;
    return PNT_OK;
  case 4:
    if (!voxel_storage)
      return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                            "the voxel medium needs PNT_MEDIUM_STANDARD_VOXEL_COUNT floats");
    fill_standard_voxels(voxel_storage);
    out->kind = PNT_MEDIUM_VOXELS;
    out->voxels = voxel_storage;
    out->voxel_res[0] = out->voxel_res[1] = out->voxel_res[2] = PNT_MEDIUM_STANDARD_VOXEL_RES;
    return PNT_OK;
  case 5:
    out->kind = PNT_MEDIUM_CLOUD;
    out->cloud_scale = 8.0f;
    out->cloud_frequency = 3.0f;
    out->cloud_threshold = 0.35f;
    out->cloud_noise_amplitude = 0.8f;
    out->cloud_octaves = 5;
    out->cloud_seed = 7;
    return PNT_OK;
  }
  return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "standard medium index out of range");
}
