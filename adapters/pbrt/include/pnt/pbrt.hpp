// pbrt.hpp — the pnt adapter for pbrt-v4-style renderers (C++17, header-only,
// no pbrt dependency of its own). See docs/pbrt.md and pbrt_patch/README.md.
//
//   pnt/pbrt/handles.hpp           Grid, Recorder: RAII over the C handles
//   pnt/pbrt/thread_recorders.hpp  ThreadRecorders: one recorder per thread
//   pnt/pbrt/segment_iterator.hpp  SegmentIterator: RayMajorantIterator-shaped
//   pnt/pbrt/clamp.hpp             ClampScattering: sigma_a, sigma_s clamp
//   pnt/pbrt/progressive.hpp       ProgressiveMajorants, Registry, Settings
//   pnt/pbrt/medium.hpp            what pbrt's media and SampleT_maj call
#ifndef PNT_PBRT_HPP
#define PNT_PBRT_HPP

#include "pbrt/clamp.hpp"
#include "pbrt/handles.hpp"
#include "pbrt/medium.hpp"
#include "pbrt/progressive.hpp"
#include "pbrt/segment_iterator.hpp"
#include "pbrt/thread_recorders.hpp"

#endif  // PNT_PBRT_HPP
