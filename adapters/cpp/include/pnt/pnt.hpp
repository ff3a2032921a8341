// SPDX-License-Identifier: Apache-2.0
// pnt.hpp — pnt's C++17 layer, renderer-independent and header-only: what
// every C++ renderer adapter (pnt-render, the pbrt-v4 adapter, yours) builds
// on instead of hand-managing the C handles.
//
//   pnt/cpp/handles.hpp           Grid, Recorder, Schedule: move-only RAII
//                                 owners of the C handles; ErrorString(status)
//   pnt/cpp/thread_recorders.hpp  ThreadRecorders: one recorder per worker
//                                 thread, created on first use, merged at the
//                                 pass boundary
//   pnt/cpp/clamp.hpp             ClampScattering: clamp (sigma_a, sigma_s)
//                                 per wavelength, keep the albedo, record
//   pnt/cpp/spectrum.hpp          Channel(): per-wavelength access to any
//                                 spectrum type
//   pnt/cpp/progressive_driver.hpp  ProgressiveDriver: the pass loop every
//                                 adapter runs (media + plan); with
//     pnt/cpp/progressive_medium.hpp  ProgressiveMedium: grid, recorders,
//                                 probe policy, per-pass history
//     pnt/cpp/pass_plan.hpp       PassPlan: discovery / warm-up / image
//                                 passes and weights from pnt_schedule
//
// Conventions (the core's, restated): nothing throws; fallible calls return
// the C pnt_status and leave the message in pnt_last_error_message(); the
// grid is read-only during a pass and changed by one thread at its boundary.
#ifndef PNT_PNT_HPP
#define PNT_PNT_HPP

#include <pnt/pnt.h>

#include "cpp/clamp.hpp"
#include "cpp/handles.hpp"
#include "cpp/pass_plan.hpp"
#include "cpp/progressive_driver.hpp"
#include "cpp/progressive_medium.hpp"
#include "cpp/spectrum.hpp"
#include "cpp/thread_recorders.hpp"

#endif  // PNT_PNT_HPP
