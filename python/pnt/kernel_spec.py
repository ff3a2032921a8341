# SPDX-License-Identifier: Apache-2.0
"""The tracking specification's lists and numbers for the Python helpers.

The Dr.Jit code (pnt.mitsuba) takes its estimator names, modes, defaults
and sanitising rule from here. The C definition is the kernel header,
adapters/kernel/include/pnt/pnt_kernel.h (PNT_K_ESTIMATORS, PNT_K_MODES,
PNT_K_FREE_FLIGHTS, PNT_K_MEDIA, PNT_K_RESIDUAL_CONTROL,
PNT_K_ADAPTIVE_FLOOR); python/tests/test_kernel_constants.py fails when a
value here differs from the header's. A tuple's position is the C id.
"""

ESTIMATORS = ("ratio", "track-length", "residual-ratio", "adaptive-ratio")
MODES = ("fixed", "clamped", "progressive")
FREE_FLIGHTS = ("delta", "weighted-delta")
MEDIA = ("constant", "ramp", "gaussians", "sine", "voxels", "cloud")

# Residual ratio tracking's default control: this x the segment majorant.
RESIDUAL_CONTROL = 0.5
# Adaptive ratio tracking's floor f in lambda = max(m - mu, f m).
ADAPTIVE_FLOOR = 0.1

# Density sanitising (pnt_k_sanitize): NaN or negative -> this value, +inf
# -> the segment majorant; both count as invalid.
INVALID_DENSITY = 0.0
