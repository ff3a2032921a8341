// SPDX-License-Identifier: Apache-2.0
// pbrt.hpp — the pnt adapter for pbrt-v4-style renderers (C++17, header-only,
// no pbrt dependency of its own). See docs/pbrt.md and pbrt_patch/README.md.
//
//   pnt/pnt.hpp                    pnt's C++ layer (Grid, Recorder,
//                                  ThreadRecorders, ClampScattering, the
//                                  ProgressiveDriver this adapter runs)
//   pnt/pbrt/segment_iterator.hpp  SegmentIterator: RayMajorantIterator-shaped
//   pnt/pbrt/progressive.hpp       ProgressiveMajorants, Registry, Settings:
//                                  pbrt's names over the driver
//   pnt/pbrt/learning.hpp          WaveKind, PbrtWaveCount: pbrt's waves
//   pnt/pbrt/medium.hpp            what pbrt's media and SampleT_maj call
#ifndef PNT_PBRT_HPP
#define PNT_PBRT_HPP

#include <pnt/pnt.hpp>

#include "pbrt/learning.hpp"
#include "pbrt/medium.hpp"
#include "pbrt/progressive.hpp"
#include "pbrt/segment_iterator.hpp"

#endif  // PNT_PBRT_HPP
