// SPDX-License-Identifier: Apache-2.0
// pnt-bench-trackers — one table: density evaluations/s and rays/s of the
// scalar, SIMD (each dispatched Highway target) and OpenCL trackers, on the
// dense trilinear grid and the procedural cloud, PROGRESSIVE ratio tracking
// with a converged grid and with a fresh (0.01) grid; ratios against the
// scalar tracker measured in the same run, medians of repeats.
// Usage: pnt-bench-trackers [rays=100000] [repeats=5] [thin|thick|all]
// All CPU trackers run on one thread; set POCL_MAX_PTHREAD_COUNT=1 to give
// PoCL one core too (per-core comparison).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <pnt/pnt_simd.h>
#ifdef PNT_BENCH_HAVE_OPENCL
#include <pnt/pnt_opencl.h>
#endif

#include "tracker_test_rays.h"

namespace {

struct Rays {
  std::vector<float> o, d;
  std::vector<pnt_rng> rngs;
  size_t n;
  explicit Rays(size_t count) : n(count) {
    o.resize(3 * n);
    d.resize(3 * n);
    rngs.resize(n);
    for (size_t i = 0; i < n; ++i) {
      pnt_rng g;
      pnt_rng_init(&g, 42, (uint32_t)i, 0, 0);
      RandomRayInUnitBox(&g, &o[3 * i], &d[3 * i]);
    }
  }
  void Reseed(uint32_t pass) {
    for (size_t i = 0; i < n; ++i) pnt_rng_init(&rngs[i], 7, (uint32_t)i, pass, 0);
  }
};

struct Result {
  double seconds;     // median process CPU time (all threads, PoCL's too)
  double wall;        // median wall-clock time
  uint64_t evaluations;
};

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

pnt_grid *MakeGrid(float initial) {
  pnt_grid_desc d;
  pnt_grid_desc_init(&d);
  d.resolution[0] = d.resolution[1] = d.resolution[2] = 32;
  d.initial_majorant = initial;
  pnt_grid *g = nullptr;
  pnt_grid_create(&d, &g);
  return g;
}

// Process CPU time: on a shared, loaded machine far steadier than the wall
// clock (other processes' time slices do not count); it includes PoCL's
// worker threads, so CPU trackers and OpenCL are compared by CPU cost.
double CpuNow() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

int main(int argc, char **argv) {
  const size_t n_rays = argc > 1 ? (size_t)std::atol(argv[1]) : 100000;
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 5;
  Rays rays(n_rays);

  // The media: the procedural cloud, and a dense 64^3 trilinear grid of it,
  // each as it is (thin: ~0.6 density evaluations per ray over ~25 majorant
  // cells, traversal-bound) and with the density x10 (thick: optical depths
  // of a few along a ray and several evaluations per ray, what a renderer's
  // rays in a real cloud see). Optional 3rd argument: "thin", "thick" or
  // "all" (default).
  const std::string which = argc > 3 ? argv[3] : "all";
  pnt_medium cloud;
  pnt_medium_standard(5, &cloud, nullptr);
  const uint32_t vr = 64;
  std::vector<float> voxels((size_t)vr * vr * vr);
  for (uint32_t z = 0; z < vr; ++z)
    for (uint32_t y = 0; y < vr; ++y)
      for (uint32_t x = 0; x < vr; ++x) {
        const float p[3] = {x / (vr - 1.0f), y / (vr - 1.0f), z / (vr - 1.0f)};
        voxels[x + vr * (y + vr * z)] = pnt_medium_density(&cloud, p);
      }
  std::vector<float> voxels10(voxels);
  for (float &v : voxels10) v *= 10.0f;
  pnt_medium dense;
  std::memset(&dense, 0, sizeof dense);
  dense.kind = PNT_MEDIUM_VOXELS;
  for (int k = 0; k < 3; ++k) {
    dense.box_min[k] = 0.0f;
    dense.box_max[k] = 1.0f;
    dense.voxel_res[k] = vr;
  }
  dense.voxels = voxels.data();
  pnt_medium dense10 = dense;
  dense10.voxels = voxels10.data();
  pnt_medium cloud10 = cloud;
  cloud10.cloud_scale *= 10.0f;
  struct Scene {
    const char *name;
    const pnt_medium *medium;
    float scale;
  };
  std::vector<Scene> scenes;
  if (which != "thick") {
    scenes.push_back({"dense 64^3", &dense, 1.0f});
    scenes.push_back({"cloud", &cloud, 1.0f});
  }
  if (which != "thin") {
    scenes.push_back({"dense x10", &dense10, 10.0f});
    scenes.push_back({"cloud x10", &cloud10, 10.0f});
  }

  std::vector<std::string> simd_targets;
  {
    std::istringstream ts(pnt_simd_compiled_targets());
    std::string t;
    while (ts >> t)
      if (pnt_simd_force_target(t.c_str())) simd_targets.push_back(t);
    pnt_simd_force_target(nullptr);
  }
#ifdef PNT_BENCH_HAVE_OPENCL
  pnt_cl_context *cl = nullptr;
  pnt_cl_context_desc cdesc;
  pnt_cl_context_desc_init(&cdesc);
  if (pnt_cl_context_create(&cdesc, &cl) != PNT_OK) {
    std::fprintf(stderr, "OpenCL: %s (skipped)\n", pnt_last_error_message());
    cl = nullptr;
  }
#endif
  std::printf("pnt-bench-trackers: %zu rays, median of %d, ratio tracking, PROGRESSIVE, "
              "32^3 majorant grid; SIMD chosen %s (compiled: %s)\n",
              n_rays, repeats, pnt_simd_chosen_target(), pnt_simd_compiled_targets());
#ifdef PNT_BENCH_HAVE_OPENCL
  if (cl) std::printf("OpenCL device: %s (%s)\n", pnt_cl_context_device_name(cl),
                      pnt_cl_context_platform_name(cl));
#endif
  std::printf("(times: process CPU time; 'wall x' = the same ratio in wall-clock time)\n");
  std::printf("\n%-11s %-9s %-13s %12s %12s %9s %9s %9s\n", "medium", "grid", "tracker",
              "Mevals/s", "Mrays/s", "evals/ray", "x scalar", "wall x");

  for (const Scene &scene : scenes) {
    const pnt_medium *med = scene.medium;
    // A converged grid: start from the maxima of the 64^3 nodes touching
    // each cell + delta (exact for the dense grid, an estimate for the
    // cloud), then progressive passes (SIMD) until clamps are rare.
    pnt_grid *converged = MakeGrid(0.01f);
    {
      const uint32_t gr = 32;
      std::vector<float> maj((size_t)gr * gr * gr, 0.01f);
      for (uint32_t z = 0; z < vr; ++z)
        for (uint32_t y = 0; y < vr; ++y)
          for (uint32_t x = 0; x < vr; ++x) {
            const float v = scene.scale * voxels[x + vr * (y + vr * z)] + 0.2f;
            const uint32_t node[3] = {x, y, z};
            uint32_t lo[3], hi[3];
            for (int k = 0; k < 3; ++k) {
              const float c = node[k] * (float)gr / (vr - 1.0f);
              lo[k] = (uint32_t)std::max(0.0f, std::ceil(c) - 1.0f);
              hi[k] = std::min(gr - 1, (uint32_t)std::floor(c));
            }
            for (uint32_t cz = lo[2]; cz <= hi[2]; ++cz)
              for (uint32_t cy = lo[1]; cy <= hi[1]; ++cy)
                for (uint32_t cx = lo[0]; cx <= hi[0]; ++cx) {
                  float &m = maj[cx + gr * (cy + gr * cz)];
                  m = std::max(m, v);
                }
          }
      pnt_grid_set_majorants(converged, maj.data(), maj.size());
    }
    {
      pnt_recorder *rec;
      pnt_recorder_create(converged, &rec);
      pnt_simd_tracker tr;
      pnt_simd_tracker_init(&tr, converged, med);
      tr.mode = PNT_MAJORANT_PROGRESSIVE;
      tr.recorder = rec;
      std::vector<float> out(n_rays);
      for (uint32_t pass = 0; pass < 10; ++pass) {
        rays.Reseed(1000 + pass);
        pnt_ray_batch b{rays.o.data(), rays.d.data(), nullptr, nullptr, n_rays};
        pnt_simd_estimate_transmittance(&tr, PNT_ESTIMATOR_RATIO, &b, rays.rngs.data(), out.data());
        pnt_pass_stats st;
        pnt_grid_end_pass(converged, &rec, 1, &st);
        if (std::getenv("PNT_BENCH_VERBOSE"))
          std::fprintf(stderr, "converge pass %u: evals %llu clamps %llu\n", pass,
                       (unsigned long long)st.evaluations, (unsigned long long)st.clamps);
        if (st.clamps * 10000 < st.evaluations) break;
      }
      pnt_recorder_destroy(rec);
    }
    for (int fresh = 0; fresh < 2; ++fresh) {
      // Runs one pass with `trace` on a grid (a copy of the converged one,
      // or a fresh 0.01 grid), returns time and evaluations of the trace.
      auto measure = [&](const std::function<uint64_t(pnt_grid *, pnt_recorder *)> &trace) {
        std::vector<double> secs, walls;
        uint64_t evals = 0;
        for (int r = 0; r < repeats; ++r) {
          pnt_grid *g = MakeGrid(0.01f);
          if (!fresh) pnt_grid_set_majorants(g, pnt_grid_majorants(converged), pnt_grid_cell_count(g));
          pnt_recorder *rec;
          pnt_recorder_create(g, &rec);
          rays.Reseed((uint32_t)r);
          const double t0 = CpuNow(), w0 = Now();
          evals = trace(g, rec);
          secs.push_back(CpuNow() - t0);
          walls.push_back(Now() - w0);
          pnt_recorder_destroy(rec);
          pnt_grid_destroy(g);
        }
        return Result{Median(secs), Median(walls), evals};
      };
      std::vector<float> out(n_rays);
      std::vector<std::pair<std::string, Result>> rows;
      rows.emplace_back("scalar", measure([&](pnt_grid *g, pnt_recorder *rec) {
        pnt_tracker tr;
        pnt_tracker_init(&tr, g, pnt_medium_density_fn, (void *)med);
        tr.mode = PNT_MAJORANT_PROGRESSIVE;
        tr.recorder = rec;
        for (size_t i = 0; i < n_rays; ++i)
          pnt_estimate_transmittance(&tr, PNT_ESTIMATOR_RATIO, &rays.o[3 * i], &rays.d[3 * i],
                                     0.0f, INFINITY, &rays.rngs[i], &out[i]);
        return tr.counts.evaluations;
      }));
      for (const std::string &t : simd_targets) {
        pnt_simd_force_target(t.c_str());
        rows.emplace_back("simd " + t, measure([&](pnt_grid *g, pnt_recorder *rec) {
          pnt_simd_tracker tr;
          pnt_simd_tracker_init(&tr, g, med);
          tr.mode = PNT_MAJORANT_PROGRESSIVE;
          tr.recorder = rec;
          pnt_ray_batch b{rays.o.data(), rays.d.data(), nullptr, nullptr, n_rays};
          pnt_simd_estimate_transmittance(&tr, PNT_ESTIMATOR_RATIO, &b, rays.rngs.data(), out.data());
          return tr.counts.evaluations;
        }));
      }
      pnt_simd_force_target(nullptr);
#ifdef PNT_BENCH_HAVE_OPENCL
      if (cl) {
        pnt_cl_medium *dm = nullptr;
        pnt_cl_medium_create(cl, med, &dm);
        // Warm-up: builds (or loads from PoCL's cache) the program once.
        {
          pnt_grid *g = MakeGrid(1.0f);
          pnt_cl_recorder *dr;
          pnt_cl_recorder_create(cl, g, &dr);
          pnt_cl_trace_desc desc;
          pnt_cl_trace_desc_init(&desc);
          pnt_cl_estimate_transmittance(dr, dm, &desc, rays.o.data(), rays.d.data(), nullptr,
                                        nullptr, 64, rays.rngs.data(), out.data());
          pnt_cl_recorder_destroy(dr);
          pnt_grid_destroy(g);
        }
        rows.emplace_back("opencl", measure([&](pnt_grid *g, pnt_recorder *) {
          pnt_cl_recorder *dr;
          pnt_cl_recorder_create(cl, g, &dr);
          pnt_cl_trace_desc desc;
          pnt_cl_trace_desc_init(&desc);
          desc.mode = PNT_MAJORANT_PROGRESSIVE;
          pnt_cl_estimate_transmittance(dr, dm, &desc, rays.o.data(), rays.d.data(), nullptr,
                                        nullptr, n_rays, rays.rngs.data(), out.data());
          pnt_recorder_counts c;
          pnt_cl_recorder_get_counts(dr, &c);
          pnt_cl_recorder_destroy(dr);
          return c.evaluations;
        }));
        pnt_cl_medium_destroy(dm);
      }
#endif
      const Result base = rows[0].second;
      const double base_rps = n_rays / base.seconds, base_wall = n_rays / base.wall;
      for (const auto &row : rows) {
        const double eps = row.second.evaluations / row.second.seconds;
        const double rps = n_rays / row.second.seconds;
        std::printf("%-11s %-9s %-13s %12.2f %12.3f %9.1f %9.2f %9.2f\n", scene.name,
                    fresh ? "fresh" : "converged", row.first.c_str(), eps * 1e-6, rps * 1e-6,
                    (double)row.second.evaluations / n_rays, rps / base_rps,
                    (n_rays / row.second.wall) / base_wall);
      }
    }
    pnt_grid_destroy(converged);
  }
#ifdef PNT_BENCH_HAVE_OPENCL
  pnt_cl_context_destroy(cl);
#endif
  return 0;
}
