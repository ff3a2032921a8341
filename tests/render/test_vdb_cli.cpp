// SPDX-License-Identifier: Apache-2.0
// The OpenVDB/NanoVDB density sources on the generated test volumes, and
// pnt-render end to end on the command line (outputs, warm start, resume).
#include "image_io.h"
#include <pnt/pnt_vdb.h>

#include <pnt/pnt.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <string>
#include <fstream>
#include <iterator>
#include <sys/stat.h>
#include <unistd.h>

using namespace pntr;

namespace {

std::string vol(const char *name) { return std::string(PNT_TEST_VOLUMES) + "/" + name; }
std::string tmp() {
  const char *d = std::getenv("PNT_TEST_TMPDIR");
  return d ? d : ".";
}
bool exists(const std::string &p) {
  struct stat st;
  return stat(p.c_str(), &st) == 0 && st.st_size > 0;
}
int run(const std::string &args) {
  std::string cmd = std::string(PNT_RENDER_BIN) + " " + args + " --quiet > /dev/null 2>&1";
  int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

}  // namespace

TEST(Vdb, GeneratedVolumesAreSmall) {
  for (const char *n : {"fog_sphere.vdb", "fog_sphere.nvdb", "fog_torus.vdb", "fog_torus.nvdb"}) {
    struct stat st;
    ASSERT_EQ(stat(vol(n).c_str(), &st), 0) << n;
    EXPECT_LT(st.st_size, 5 * 1024 * 1024) << n;
  }
}

TEST(Vdb, VdbAndNanoVdbAgreeAndOracleBounds) {
  if (!pnt_vdb_has_openvdb()) GTEST_SKIP() << "no OpenVDB in this build";
  for (const char *base : {"fog_sphere", "fog_torus"}) {
    pnt_vdb_volume *a = nullptr, *b = nullptr;
    ASSERT_EQ(pnt_vdb_load(vol((std::string(base) + ".vdb").c_str()).c_str(), "density", &a), PNT_OK) << pnt_last_error_message();
    ASSERT_EQ(pnt_vdb_load(vol((std::string(base) + ".nvdb").c_str()).c_str(), "density", &b), PNT_OK) << pnt_last_error_message();
    float lo[3], hi[3], lo2[3], hi2[3];
    pnt_vdb_bounds(a, lo, hi);
    pnt_vdb_bounds(b, lo2, hi2);
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(lo[k], lo2[k]);
      EXPECT_EQ(hi[k], hi2[k]);
    }
    EXPECT_GT(pnt_vdb_max_value(a), 0.5f);
    EXPECT_EQ(pnt_vdb_max_value(a), pnt_vdb_max_value(b));
    const uint32_t res[3] = {8, 8, 8};
    std::vector<float> cells(512);
    ASSERT_EQ(pnt_vdb_cell_maxima(b, lo, hi, res, cells.data()), PNT_OK) << pnt_last_error_message();
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(0, 1);
    int nonzero = 0;
    for (int i = 0; i < 20000; ++i) {
      float p[3];
      uint32_t c[3];
      for (int k = 0; k < 3; ++k) {
        p[k] = lo[k] + u(rng) * (hi[k] - lo[k]);
        c[k] = std::min(7u, uint32_t((p[k] - lo[k]) / (hi[k] - lo[k]) * 8));
      }
      float da = pnt_vdb_density(a, p), db = pnt_vdb_density(b, p);
      ASSERT_EQ(da, db);  // the same voxels, the same sampler
      ASSERT_LE(db, cells[c[0] + 8 * (c[1] + 8 * c[2])] * (1 + 1e-6f)) << "oracle is not a bound";
      nonzero += db > 0;
    }
    EXPECT_GT(nonzero, 2000);
    // Outside the bounds the density is zero.
    float far[3] = {hi[0] + 1, hi[1], hi[2]};
    EXPECT_EQ(pnt_vdb_density(a, far), 0.0f);
    pnt_vdb_destroy(a);
    pnt_vdb_destroy(b);
  }
  pnt_vdb_volume *v = nullptr;
  EXPECT_NE(pnt_vdb_load(vol("fog_sphere.nvdb").c_str(), "nope", &v), PNT_OK);
  EXPECT_NE(std::string(pnt_last_error_message()).find("nope"), std::string::npos);
  EXPECT_EQ(pnt_vdb_load("/nonexistent.nvdb", "", &v), PNT_ERROR_IO);
  EXPECT_NE(pnt_vdb_load("x.txt", "", &v), PNT_OK);
}

TEST(RenderCli, DefaultSceneWritesExrPngGridAndWarmStarts) {
  std::string o = tmp() + "/cli_default";
  ASSERT_EQ(run("--default --width 24 --height 16 --passes 4 --aov --stats " + o + ".json -o " + o + ".exr"), 0);
  EXPECT_TRUE(exists(o + ".png"));
  EXPECT_TRUE(exists(o + ".json"));
  pnt_grid *g = nullptr;
  ASSERT_EQ(pnt_grid_load((o + ".pntgrid").c_str(), &g), PNT_OK);
  pnt_grid_destroy(g);
  if (have_exr()) {
    int w, h;
    std::vector<float> rgb;
    std::vector<std::vector<float>> extra;
    std::string err;
    ASSERT_EQ(PNT_OK, read_exr(o + ".exr", &w, &h, &rgb,
                               {"aov.evaluations", "aov.clamp_rate_last", "aov.clamp_rate_all"},
                               &extra))
        << pnt_last_error_message();
    EXPECT_EQ(w, 24);
    EXPECT_EQ(h, 16);
    double s = 0;
    for (float v : rgb) { ASSERT_TRUE(std::isfinite(v)); s += v; }
    EXPECT_GT(s, 0);
  }
  EXPECT_EQ(run("--default --width 24 --height 16 --passes 2 --load-grid " + o + ".pntgrid -o " + o + "_warm.exr"), 0);
  EXPECT_NE(run("--default --width 24 --height 16 --passes 2 --grid-res 9 --load-grid " + o + ".pntgrid -o " + o + "_bad.exr"), 0);
  EXPECT_EQ(run("--bogus-flag"), 2);
  EXPECT_NE(run("/nonexistent/scene.pbrt"), 0);
}

TEST(RenderCli, ResumeEqualsUninterrupted) {
  if (!have_exr()) GTEST_SKIP() << "no OpenEXR in this build";
  std::string o = tmp() + "/cli_resume";
  const std::string common = " --default --width 20 --height 12 --seed 4 --threads 2 ";
  ASSERT_EQ(run(common + "--passes 6 -o " + o + "_straight.exr"), 0);
  ASSERT_EQ(run(common + "--passes 3 --checkpoint-every 3 -o " + o + ".exr"), 0);
  ASSERT_EQ(run(common + "--passes 6 --resume -o " + o + ".exr"), 0);
  int w, h;
  std::vector<float> a, b;
  std::vector<std::vector<float>> none;
  std::string err;
  ASSERT_EQ(PNT_OK, read_exr(o + "_straight.exr", &w, &h, &a, {}, &none)) << pnt_last_error_message();
  ASSERT_EQ(PNT_OK, read_exr(o + ".exr", &w, &h, &b, {}, &none)) << pnt_last_error_message();
  EXPECT_EQ(a, b);
}

TEST(RenderCli, RendersVdbAndNanoVdbVolumes) {
  for (const char *n : {"fog_torus.nvdb", "fog_sphere.vdb"}) {
    if (std::string(n).find(".vdb") != std::string::npos && !pnt_vdb_has_openvdb()) continue;
    std::string o = tmp() + "/cli_" + n;
    for (const char *mode : {"progressive", "oracle", "constant:5", "fixed"})
      EXPECT_EQ(run(std::string("--volume ") + vol(n) + " --width 16 --height 16 --passes 2 --mode " + mode +
                    " -o " + o + ".exr"), 0) << n << " " << mode;
  }
}

// Corrupted or non-regular NanoVDB input (issue 12): every flipped voxel
// byte, a truncation and a FIFO are an error with a message, never a crash,
// a hang or a silently wrong volume (pnt-make-volumes writes full checksums).
TEST(Vdb, CorruptNanoVdbIsRejected) {
  std::ifstream in(vol("fog_sphere.nvdb"), std::ios::binary);
  std::string good((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(good.size(), 1000u);
  const std::string path = tmp() + "/corrupt.nvdb";
  auto load = [&](const std::string &bytes, std::string *msg) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
    pnt_vdb_volume *v = nullptr;
    int rc = pnt_vdb_load(path.c_str(), "density", &v) == PNT_OK ? 0 : 1;
    *msg = pnt_last_error_message();
    pnt_vdb_destroy(v);
    return rc;
  };
  std::string msg;
  ASSERT_EQ(0, load(good, &msg)) << msg;
  for (double at : {0.3, 0.5, 0.7, 0.9}) {
    std::string bad = good;
    bad[size_t(at * double(bad.size()))] ^= 0x5a;
    EXPECT_EQ(1, load(bad, &msg)) << "flip at " << at;
    EXPECT_FALSE(msg.empty());
  }
  EXPECT_EQ(1, load(good.substr(0, good.size() / 2), &msg));
  EXPECT_FALSE(msg.empty());
  const std::string fifo = tmp() + "/fifo.nvdb";
  unlink(fifo.c_str());
  ASSERT_EQ(0, mkfifo(fifo.c_str(), 0644));
  pnt_vdb_volume *v = nullptr;
  EXPECT_EQ(PNT_ERROR_IO, pnt_vdb_load(fifo.c_str(), "density", &v));
  const std::string err = pnt_last_error_message();
  EXPECT_NE(err.find("not a regular file"), std::string::npos) << err;
}
