/* SPDX-License-Identifier: Apache-2.0 */
/* A renderer-owned density in OpenCL C: the tilted ramp of
 * tests/simd/user_density.c, sigma(p) = base + slope (x + y + z) on the unit
 * box, 0 outside. params = {base, slope} as float bits; data unused. No
 * contraction, so it rounds like the C version. */
#pragma OPENCL FP_CONTRACT OFF

float pnt_density(__global const uint *params, __global const float *data, float3 p) {
  (void)data;
  if (!(p.x >= 0.0f && p.x <= 1.0f && p.y >= 0.0f && p.y <= 1.0f && p.z >= 0.0f &&
        p.z <= 1.0f))
    return 0.0f;
  return as_float(params[0]) + as_float(params[1]) * (p.x + p.y + p.z);
}
