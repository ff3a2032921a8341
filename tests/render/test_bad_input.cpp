// SPDX-License-Identifier: Apache-2.0
// What a new (or hostile) user feeds pnt-render: every case is an error with
// file:line (or a clear message) and a non-zero exit, in bounded time and
// memory — never an uncaught exception, a hang or a silently ruined render.
// One test per row of tests/README.md's bad-input inventory (renderer part).
#include "render.h"
#include "scene.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

using namespace pntr;

namespace {

std::string dir() {
  static std::string d = [] {
    const char *t = std::getenv("PNT_TEST_TMPDIR");
    std::string p = std::string(t ? t : "/tmp") + "/bad_input";
    mkdir(p.c_str(), 0755);
    return p;
  }();
  return d;
}
std::string write(const std::string &name, const std::string &text) {
  std::string p = dir() + "/" + name;
  FILE *f = std::fopen(p.c_str(), "wb");
  if (f) std::fputs(text.c_str(), f), std::fclose(f);
  return p;
}
const char *kHead = "Camera \"perspective\"\nWorldBegin\nLightSource \"infinite\"\n";
const char *kSphere =
    "AttributeBegin\nMediumInterface \"m\" \"\"\nMaterial \"interface\"\n"
    "Shape \"sphere\"\nAttributeEnd\n";

// Parses a scene file made of kHead + body; returns the error ("" if ok).
std::string parse_file_error(const std::string &name, const std::string &body) {
  Scene s;
  std::string err;
  const auto t0 = std::chrono::steady_clock::now();
  bool ok = parse_scene_file(write(name, kHead + body), &s) == PNT_OK;
  if (!ok) err = pnt_last_error_message();
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
  return ok ? "" : err;
}
bool has(const std::string &s, const char *part) { return s.find(part) != std::string::npos; }

int run(const std::string &args) {
  std::string cmd = std::string(PNT_RENDER_BIN) + " " + args + " --quiet > /dev/null 2>&1";
  int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

}  // namespace

TEST(BadInput, IncludeOfADirectoryOrEmptyNameIsAFileLineError) {
  mkdir((dir() + "/adir").c_str(), 0755);
  std::string e = parse_file_error("inc_dir.pbrt", "Include \"adir\"\n");
  EXPECT_TRUE(has(e, "inc_dir.pbrt:4: Include") && has(e, "not a regular file")) << e;
  e = parse_file_error("inc_empty.pbrt", "Include \"\"\n");
  EXPECT_TRUE(has(e, "inc_empty.pbrt:4: Include: empty file name")) << e;
}

TEST(BadInput, IncludeOfDevZeroOrAFifoFailsAtOnce) {
  std::string e = parse_file_error("inc_zero.pbrt", "Include \"/dev/zero\"\n");
  EXPECT_TRUE(has(e, ":4: Include") && has(e, "not a regular file")) << e;
  std::string fifo = dir() + "/a.fifo";
  unlink(fifo.c_str());
  ASSERT_EQ(0, mkfifo(fifo.c_str(), 0644));
  e = parse_file_error("inc_fifo.pbrt", "Include \"a.fifo\"\n");
  EXPECT_TRUE(has(e, "not a regular file")) << e;
  Scene s;
  EXPECT_NE(PNT_OK, parse_scene_file(fifo, &s));  // the scene file itself
  EXPECT_TRUE(has(e, "not a regular file")) << e;
  e = parse_file_error("spd_fifo.pbrt",
                       "MakeNamedMedium \"m\" \"string type\" \"homogeneous\" "
                       "\"spectrum sigma_a\" \"a.fifo\"\n");
  EXPECT_TRUE(has(e, ":4:") && has(e, "unreadable file")) << e;
}

TEST(BadInput, IncludeDepthAndSizeAreBounded) {
  write("self.pbrt", "Include \"self.pbrt\"\n");
  std::string e = parse_file_error("inc_self.pbrt", "Include \"self.pbrt\"\n");
  EXPECT_TRUE(has(e, "nested more than 16 deep")) << e;
  std::string big(2000, '#');
  write("big.pbrt", big + "\n");
  ParseOptions o;
  o.max_file_bytes = 1000;
  std::string text = std::string(kHead) + "Include \"big.pbrt\"\n";
  Scene s;
  EXPECT_NE(PNT_OK, parse_scene_buffer(text.data(), text.size(), "t.pbrt", dir(), o, &s));
  e = pnt_last_error_message();
  EXPECT_TRUE(has(e, "t.pbrt:4: Include") && has(e, "more than the limit of 1000")) << e;
  o.max_file_bytes = 1 << 20;
  o.max_total_bytes = 3000;  // two includes of 2001 bytes pass it
  text += "Include \"big.pbrt\"\n";
  EXPECT_NE(PNT_OK, parse_scene_buffer(text.data(), text.size(), "t.pbrt", dir(), o, &s));
  e = pnt_last_error_message();
  EXPECT_TRUE(has(e, "t.pbrt:5:")) << e;
}

TEST(BadInput, MeshIndicesAreChecked) {
  const std::string box =
      "MakeNamedMedium \"m\" \"string type\" \"homogeneous\"\nAttributeBegin\n"
      "MediumInterface \"m\" \"\"\nMaterial \"interface\"\nShape \"trianglemesh\" \"point3 P\" "
      "[0 0 0 1 0 0 0 1 0 1 1 0 0 0 1 1 0 1 0 1 1 1 1 1] ";
  auto mesh = [&](const std::string &indices) {
    return parse_file_error("mesh.pbrt", box + indices + "\nAttributeEnd\n");
  };
  EXPECT_EQ("", mesh("\"integer indices\" [0 1 2 2 1 3]"));
  EXPECT_EQ("", mesh(""));  // optional: the box is P's bounding box
  EXPECT_TRUE(has(mesh("\"integer indices\" [0 1 8]"), "index 8 is not a vertex index in [0, 8)"));
  EXPECT_TRUE(has(mesh("\"integer indices\" [0 -1 2]"), "index -1"));
  EXPECT_TRUE(has(mesh("\"integer indices\" [0 1.5 2]"), "index 1.5"));
  EXPECT_TRUE(has(mesh("\"integer indices\" [0 1 2 3]"), "multiple of 3"));
  EXPECT_TRUE(has(mesh("\"float indices\" [0 1 2]"), "multiple of 3 integers"));
}

TEST(BadInput, CloudFrequencyOverflowIsRejectedAtSetup) {
  std::string text = std::string(kHead) +
                     "MakeNamedMedium \"m\" \"string type\" \"cloud\" \"float frequency\" 1e30\n" +
                     kSphere;
  Scene s;
  std::string err;
  ASSERT_EQ(PNT_OK, parse_scene_buffer(text.data(), text.size(), "t.pbrt", ".", false, &s)) << pnt_last_error_message();
  Renderer r;
  EXPECT_NE(PNT_OK, r.setup(s, RenderSettings()));
  err = pnt_last_error_message();
  EXPECT_TRUE(has(err, "t.pbrt:4:") && has(err, "frequency")) << err;
}

TEST(BadInput, HugeFilmIsRefusedBeforeAllocating) {
  Scene s = default_scene();
  s.width = s.height = kMaxImageSide;  // the parser's own limit
  RenderSettings rs;
  rs.threads = 1;
  Renderer r;
  std::string err;
  EXPECT_NE(PNT_OK, r.setup(s, rs));
  err = pnt_last_error_message();
  EXPECT_TRUE(has(err, "--max-film-memory")) << err;
  s.width = s.height = 64;  // a small one is fine under the same cap
  Renderer ok;
  EXPECT_EQ(PNT_OK, ok.setup(s, rs)) << pnt_last_error_message();
}

// One voxel of 1e30 (a shader bug) in a uniformgrid: the progressive grid
// stops at the cap instead of keeping 1e30 for good, so passes stay cheap.
TEST(BadInput, OutlierDensityIsCappedByMaxMajorant) {
  std::string text = std::string(kHead) +
                     "MakeNamedMedium \"m\" \"string type\" \"uniformgrid\" \"integer nx\" 2 "
                     "\"integer ny\" 2 \"integer nz\" 2 \"point3 p0\" [-1 -1 -1] \"point3 p1\" "
                     "[1 1 1] \"float density\" [0.5 0.5 0.5 0.5 0.5 0.5 0.5 1e30]\n" +
                     kSphere;
  Scene s;
  std::string err;
  ASSERT_EQ(PNT_OK, parse_scene_buffer(text.data(), text.size(), "t.pbrt", ".", false, &s)) << pnt_last_error_message();
  s.width = s.height = 8;
  RenderSettings rs;
  rs.threads = 1;
  rs.max_majorant = 1e4f;
  rs.grid_res = 4;
  Renderer r;
  ASSERT_EQ(PNT_OK, r.setup(s, rs)) << pnt_last_error_message();
  const auto t0 = std::chrono::steady_clock::now();
  for (int p = 0; p < 3; ++p) ASSERT_EQ(PNT_OK, r.render_pass(nullptr, nullptr)) << pnt_last_error_message();
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 20.0);
  pnt_grid_summary gs;
  pnt_grid_summarize(r.grid(), &gs);
  EXPECT_EQ(1e4f, gs.max_majorant);  // reached the cap, never above it
}

TEST(BadInput, CliCheckpointFailureExitsNonZero) {
  const std::string out = dir() + "/ckpt_fail";
  EXPECT_EQ(0, run("--default --width 8 --height 6 --passes 2 --threads 1 -o " + out + ".exr"));
  EXPECT_EQ(1, run("--default --width 8 --height 6 --passes 2 --threads 1 --checkpoint-every 1 "
                   "--checkpoint " + dir() + "/no/such/dir/x.ckpt -o " + out + ".exr"));
  EXPECT_EQ(1, run("--default --width 16384 --height 16384 --passes 1 -o " + out + ".exr"));
  EXPECT_EQ(2, run("--default --max-majorant nan"));
  std::string fifo = dir() + "/grid.fifo";
  unlink(fifo.c_str());
  ASSERT_EQ(0, mkfifo(fifo.c_str(), 0644));
  EXPECT_EQ(1, run("--default --width 8 --height 6 --passes 1 --load-grid " + fifo + " -o " + out +
                   ".exr"));
  // --resume from a FIFO checkpoint fails at once instead of blocking.
  EXPECT_EQ(1, run("--default --width 8 --height 6 --passes 1 --threads 1 --resume --checkpoint " +
                   fifo + " -o " + out + ".exr"));
  // Images and checkpoints go through the atomic writer: never onto a FIFO.
  const std::string fifo_exr = dir() + "/image_fifo.exr";
  unlink(fifo_exr.c_str());
  ASSERT_EQ(0, mkfifo(fifo_exr.c_str(), 0644));
  EXPECT_EQ(1, run("--default --width 8 --height 6 --passes 1 --threads 1 -o " + fifo_exr));
  struct stat st;
  ASSERT_EQ(0, lstat(fifo_exr.c_str(), &st));
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
}

// The guard rail is visible: pnt-render warns when a cell reaches the cap.
TEST(BadInput, CliWarnsWhenAnOutlierHitsTheCap) {
  const std::string scene = write(
      "outlier.pbrt",
      std::string(kHead) +
          "MakeNamedMedium \"m\" \"string type\" \"uniformgrid\" \"integer nx\" 2 "
          "\"integer ny\" 2 \"integer nz\" 2 \"point3 p0\" [-1 -1 -1] \"point3 p1\" [1 1 1] "
          "\"float density\" [0.5 0.5 0.5 0.5 0.5 0.5 0.5 1e30]\n" +
          kSphere);
  const std::string log = dir() + "/outlier.log";
  std::string cmd = std::string(PNT_RENDER_BIN) + " " + scene +
                    " --width 8 --height 8 --passes 2 --threads 1 --grid-res 4 --max-majorant 1e4"
                    " --quiet -o " + dir() + "/outlier.exr > /dev/null 2> " + log;
  ASSERT_EQ(0, std::system(cmd.c_str()));
  FILE *f = std::fopen(log.c_str(), "rb");
  ASSERT_NE(nullptr, f);
  std::string text(1 << 16, '\0');
  text.resize(std::fread(&text[0], 1, text.size(), f));
  std::fclose(f);
  EXPECT_TRUE(has(text, "reached the cap --max-majorant 10000")) << text;
}
