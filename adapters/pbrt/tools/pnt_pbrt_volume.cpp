// SPDX-License-Identifier: Apache-2.0
// pnt_pbrt_volume — writes the test volumes of pbrt_patch/scenes: our own
// smooth two-blob density with a ripple, on [0,1]^3, as
//   uniformgrid <res> <out.pbrt> [extra params...]
//       a pbrt-v4 MakeNamedMedium "vol" statement of type "uniformgrid"
//       (extra params, e.g. '"bool progressive" true', are appended);
//   nanovdb <res> <out.nvdb>
//       a NanoVDB fog volume named "density" (needs NanoVDB's headers);
//   max <res>
//       prints the largest sample value (the grid's true maximum).
// Generated at use time so no binary or large file is committed.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#if defined(PNT_HAVE_NANOVDB)
#include <nanovdb/util/GridBuilder.h>
#include <nanovdb/util/IO.h>
#endif

namespace {

// The density at p in [0,1]^3: two Gaussian blobs modulated by a ripple,
// faded to 0 at the box faces. Its maximum is about 4.
double Density(double x, double y, double z) {
  auto blob = [&](double cx, double cy, double cz, double r, double a) {
    double dx = x - cx, dy = y - cy, dz = z - cz;
    return a * std::exp(-(dx * dx + dy * dy + dz * dz) / (r * r));
  };
  double d = blob(0.42, 0.45, 0.5, 0.2, 3.0) + blob(0.66, 0.62, 0.45, 0.12, 2.0);
  d *= 1.0 + 0.4 * std::sin(23 * x) * std::sin(19 * y) * std::sin(17 * z);
  auto fade = [](double t) { return std::min(1.0, 8.0 * std::min(t, 1.0 - t)); };
  d *= fade(x) * fade(y) * fade(z);
  return d < 1e-3 ? 0.0 : d;
}

int Usage() {
  std::fprintf(stderr,
               "usage: pnt_pbrt_volume uniformgrid <res> <out.pbrt> [params...]\n"
               "       pnt_pbrt_volume nanovdb <res> <out.nvdb>\n"
               "       pnt_pbrt_volume max <res>\n");
  return 2;
}

int WriteUniformGrid(int n, const char *path, int argc, char **argv) {
  std::FILE *f = std::fopen(path, "w");
  if (!f) {
    std::perror(path);
    return 1;
  }
  std::fprintf(f,
               "# written by pnt_pbrt_volume uniformgrid %d\n"
               "MakeNamedMedium \"vol\" \"string type\" \"uniformgrid\"\n"
               "  \"integer nx\" %d \"integer ny\" %d \"integer nz\" %d\n"
               "  \"point3 p0\" [0 0 0] \"point3 p1\" [1 1 1]\n",
               n, n, n, n);
  for (int i = 0; i < argc; ++i) std::fprintf(f, "  %s\n", argv[i]);
  std::fprintf(f, "  \"float density\" [\n");
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y) {
      for (int x = 0; x < n; ++x)
        std::fprintf(f, " %.5g",
                     Density((x + 0.5) / n, (y + 0.5) / n, (z + 0.5) / n));
      std::fprintf(f, "\n");
    }
  std::fprintf(f, "  ]\n");
  return std::fclose(f) == 0 ? 0 : 1;
}

int WriteNanoVDB(int n, const char *path) {
#if defined(PNT_HAVE_NANOVDB)
  try {
    nanovdb::GridBuilder<float> builder(0.f, nanovdb::GridClass::FogVolume);
    auto value = [n](const nanovdb::Coord &ijk) {
      return float(Density(double(ijk[0]) / n, double(ijk[1]) / n,
                           double(ijk[2]) / n));
    };
    builder(value, nanovdb::CoordBBox(nanovdb::Coord(0), nanovdb::Coord(n - 1)));
    auto handle = builder.getHandle<>(1.0 / n, nanovdb::Vec3d(0), "density");
    nanovdb::io::writeGrid(path, handle);
  } catch (const std::exception &e) {
    std::fprintf(stderr, "%s: %s\n", path, e.what());
    return 1;
  }
  return 0;
#else
  (void)n;
  std::fprintf(stderr, "%s: built without NanoVDB headers\n", path);
  return 1;
#endif
}

}  // namespace

int main(int argc, char **argv) {
  if (argc < 3) return Usage();
  const std::string mode = argv[1];
  const int n = std::atoi(argv[2]);
  if (n < 2 || n > 512) return Usage();
  if (mode == "uniformgrid" && argc >= 4)
    return WriteUniformGrid(n, argv[3], argc - 4, argv + 4);
  if (mode == "nanovdb" && argc == 4) return WriteNanoVDB(n, argv[3]);
  if (mode == "max") {
    double m = 0;
    for (int z = 0; z < n; ++z)
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x)
          m = std::max(m, Density((x + 0.5) / n, (y + 0.5) / n, (z + 0.5) / n));
    std::printf("%.6g\n", m);
    return 0;
  }
  return Usage();
}
