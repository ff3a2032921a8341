// SPDX-License-Identifier: Apache-2.0
// Issue 22 ("Hardening 3"), pnt-render: one test per defect, named after
// it (rows in tests/README.md's pnt-render table). Command-line cases run
// the parser directly or the pnt-render binary; renderer cases use the
// analytic media of render_test_util.h.
#include "checkpoint_io.h"
#include "options.h"
#include "render.h"
#include "render_test_util.h"
#include "scene.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <string>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

using namespace pntr;

namespace {

// A folder per test: CTest runs these tests as parallel processes, which
// overwrote each other's run.log and files in one shared folder.
std::string dir() {
  const char *t = std::getenv("PNT_TEST_TMPDIR");
  std::string p = std::string(t ? t : "/tmp") + "/hardening3";
  mkdir(p.c_str(), 0755);
  const ::testing::TestInfo *info = ::testing::UnitTest::GetInstance()->current_test_info();
  if (info) {
    p += std::string("/") + info->name();
    mkdir(p.c_str(), 0755);
  }
  return p;
}
bool has(const std::string &s, const char *part) { return s.find(part) != std::string::npos; }

// parse_command_line over {"pnt-render", args...}; the error ("" if ok).
std::string parse(std::vector<std::string> args, CliOptions *o = nullptr) {
  args.insert(args.begin(), "pnt-render");
  std::vector<char *> argv;
  for (std::string &a : args) argv.push_back(&a[0]);
  CliOptions local;
  std::string err;
  bool ok = parse_command_line(int(argv.size()), argv.data(), o ? o : &local) == PNT_OK;
  if (!ok) err = pnt_last_error_message();
  EXPECT_EQ(ok, err.empty()) << err;
  return ok ? "" : err;
}

// Runs pnt-render with `args` (a shell word list) and --quiet; the exit
// status, stderr+stdout in *log.
// A timeout (seconds) turns a hang into exit 124.
int run(const std::string &args, std::string *log = nullptr, int timeout = 0) {
  const std::string out = dir() + "/run.log";
  std::string cmd = (timeout ? "timeout -s KILL " + std::to_string(timeout) + " " : std::string()) +
                    PNT_RENDER_BIN + " " + args + " --quiet > " + out + " 2>&1";
  int rc = std::system(cmd.c_str());
  if (log) {
    log->clear();
    if (FILE *f = std::fopen(out.c_str(), "rb")) {
      char buf[4096];
      for (size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) log->append(buf, n);
      std::fclose(f);
    }
  }
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

bool exists(const std::string &p) {
  struct stat st;
  return lstat(p.c_str(), &st) == 0;
}

}  // namespace

// Defect 15: strtoull skipped the space and negated: --passes " -1" was
// 2^64-1 passes (rendered forever); likewise every other integer option.
TEST(Hardening3, IntegerOptionsWithASpaceOrSignAreRefused) {
  for (const char *opt : {"--passes", "--checkpoint-every", "--seed", "--evals", "--width",
                          "--height", "--max-depth", "--grid-res", "--spp", "--threads"}) {
    for (const char *bad : {" -1", "-1", " 1", "1 ", "+1", "0x10", "1e3", "", "\t2",
                            "18446744073709551616"}) {
      const std::string e = parse({opt, bad});
      EXPECT_TRUE(has(e, "bad value")) << opt << " '" << bad << "': " << e;
    }
  }
  CliOptions o;
  EXPECT_EQ("", parse({"--passes", "12", "--seed", "18446744073709551615", "--evals", "7",
                       "--checkpoint-every", "3"}, &o));
  EXPECT_EQ(12u, o.passes);
  EXPECT_EQ(UINT64_MAX, o.rs.seed);
  EXPECT_EQ(7u, o.evals_budget);
  EXPECT_EQ(3u, o.checkpoint_every);
}

// Defect 14: the core's schedule reads a budget of 0 as "unlimited", so
// --discovery-budget 0 ran every discovery round (4 rounds, 1.2M
// evaluations on the default scene) while 1e-30 ran none. 0 means none:
// the same render as --no-discovery.
TEST(Hardening3, DiscoveryBudgetZeroMeansNoDiscovery) {
  const Scene s = pntr_test::box_scene(12, 10, 1.0f, true);
  auto render = [&](double budget, bool discovery, std::vector<float> *img) {
    RenderSettings rs;
    rs.threads = 1;
    rs.discovery = discovery;
    rs.discovery_budget = budget;
    Renderer r;
    if (!pntr_test::setup(r, s, pntr_test::analytic(2, 30.0f, Rgb(0.9f), 0.3f, s), rs)) return 0u;
    std::string err;
    for (int p = 0; p < 2; ++p) EXPECT_EQ(PNT_OK, r.render_pass(nullptr, nullptr)) << pnt_last_error_message();
    r.image(img);
    if (r.discovery_rounds() == 0) EXPECT_EQ(0u, r.discovery_evaluations());
    return r.discovery_rounds();
  };
  std::vector<float> zero, off, some;
  EXPECT_EQ(0u, render(0.0, true, &zero));
  EXPECT_EQ(0u, render(16.0, false, &off));
  EXPECT_EQ(zero, off);
  EXPECT_GE(render(16.0, true, &some), 1u);  // the control: a budget discovers
}

// Defect 12: a majorant of 3e38 makes every tracker call stop at its work
// bound with TOO_LARGE ("escaped, weight 0"); pnt-render ignored the status,
// rendered the medium black and exited 0, and the cap warning then said a
// density at or above --max-majorant had been seen. Now the pass fails
// with a message, nothing of it stays, and the CLI exits 1.
TEST(Hardening3, TrackerTooLargeStatusFailsThePass) {
  const Scene s = pntr_test::box_scene(8, 6, 1.0f, true);
  for (TrackerBackend tb : {TrackerBackend::Scalar, TrackerBackend::Simd}) {
    for (int variant = 0; variant < 2; ++variant) {
      RenderSettings rs;
      rs.threads = 1;
      rs.tracker = tb;
      if (variant == 0) {
        rs.mode = MajorantMode::Constant;
        rs.constant = 3e38f;
      } else {
        rs.initial = rs.max_majorant = 3e38f;
      }
      Renderer r;
      ASSERT_TRUE(pntr_test::setup(r, s, pntr_test::analytic(2, 30.0f, Rgb(0.9f), 0.3f, s), rs));
      std::string err;
      EXPECT_NE(PNT_OK, r.render_pass(nullptr, nullptr));
      err = pnt_last_error_message();
      EXPECT_TRUE(has(err, "work bound") && has(err, "TOO_LARGE")) << err;
      EXPECT_EQ(0u, r.passes());
    }
  }
  // the control: an ordinary constant majorant renders
  RenderSettings rs;
  rs.threads = 1;
  rs.mode = MajorantMode::Constant;
  rs.constant = 100.0f;
  Renderer ok;
  ASSERT_TRUE(pntr_test::setup(ok, s, pntr_test::analytic(2, 30.0f, Rgb(0.9f), 0.3f, s), rs));
  std::string err;
  EXPECT_EQ(PNT_OK, ok.render_pass(nullptr, nullptr)) << pnt_last_error_message();
}

TEST(Hardening3, CliTrackerTooLargeExitsNonZeroWithoutTheCapWarning) {
  const std::string o = " --default --width 8 --height 6 --passes 1 --threads 1 --no-save-grid -o " +
                        dir() + "/too_large.exr";
  std::string log;
  EXPECT_EQ(1, run("--mode constant:3e38" + o, &log));
  EXPECT_TRUE(has(log, "work bound")) << log;
  EXPECT_EQ(1, run("--initial 3e38 --max-majorant 3e38" + o, &log));
  EXPECT_TRUE(has(log, "work bound")) << log;
  EXPECT_FALSE(has(log, "reached the cap")) << log;
  // a grid that starts AT the cap (no TOO_LARGE) gets no "density seen" warning
  EXPECT_EQ(0, run("--initial 5 --max-majorant 5" + o, &log)) << log;
  EXPECT_FALSE(has(log, "reached the cap")) << log;
}

// Defect 7: --reference was read by OpenEXR after the render, with a
// blocking open: a FIFO hung pnt-render forever after the images were
// written. Now it is read (regular files only) and its size checked before
// the first pass. (`timeout` turns the old hang into a failure.)
TEST(Hardening3, ReferenceFifoFailsBeforeRendering) {
  const std::string fifo = dir() + "/ref.fifo", out = dir() + "/ref_fifo";
  unlink(fifo.c_str());
  ASSERT_EQ(0, mkfifo(fifo.c_str(), 0644));
  unlink((out + ".exr").c_str());
  std::string log;
  EXPECT_EQ(1, run("--default --width 8 --height 6 --passes 1 --threads 1 --no-save-grid "
                   "--reference " + fifo + " -o " + out + ".exr", &log, 20));
  EXPECT_TRUE(has(log, "--reference") && has(log, "not a regular file")) << log;
  EXPECT_FALSE(exists(out + ".exr"));  // refused before rendering
}

// Defect 24 (pnt-render part): -o dir/ wrote hidden dir/.exr, .png and
// .pntgrid and exited 0; a missing --reference exited 0 (RMSE silently left
// out); an unwritable output directory failed only after the render; after
// a failed EXR write the summary still said "wrote ....exr".
TEST(Hardening3, CliOutputAndReferenceAreCheckedBeforeRendering) {
  const std::string o = "--default --width 8 --height 6 --passes 1 --threads 1 ";
  const std::string d = dir() + "/outdir";
  mkdir(d.c_str(), 0755);
  for (const char *hidden : {"/.exr", "/.png", "/.pntgrid", "/.ckpt"}) unlink((d + hidden).c_str());
  std::string log;
  EXPECT_EQ(1, run(o + "-o " + d + "/", &log));
  EXPECT_TRUE(has(log, "names a directory")) << log;
  EXPECT_EQ(1, run(o + "-o " + d, &log));
  EXPECT_TRUE(has(log, "names a directory")) << log;
  for (const char *hidden : {"/.exr", "/.png", "/.pntgrid"}) EXPECT_FALSE(exists(d + hidden)) << hidden;

  const std::string out = dir() + "/ref_missing";
  unlink((out + ".exr").c_str());
  EXPECT_EQ(1, run(o + "--reference " + dir() + "/no_such_ref.exr -o " + out + ".exr", &log));
  EXPECT_TRUE(has(log, "--reference") && has(log, "no_such_ref.exr")) << log;
  EXPECT_FALSE(exists(out + ".exr"));

  // a regular file where the output directory should be: refused up front
  // (no summary line: nothing was rendered)
  const std::string file = dir() + "/plain_file";
  if (FILE *f = std::fopen(file.c_str(), "wb")) std::fclose(f);
  EXPECT_EQ(1, run(o + "-o " + file + "/x.exr", &log));
  EXPECT_TRUE(has(log, "cannot write into")) << log;
  EXPECT_FALSE(has(log, "density evaluations")) << log;

  // the EXR write fails (a FIFO in its place), the PNG does not: the
  // summary names only the PNG and the grid
  const std::string fifo_base = dir() + "/exr_fifo";
  unlink((fifo_base + ".exr").c_str());
  ASSERT_EQ(0, mkfifo((fifo_base + ".exr").c_str(), 0644));
  EXPECT_EQ(1, run(o + "-o " + fifo_base + ".exr", &log));
  EXPECT_FALSE(has(log, ("wrote " + fifo_base + ".exr").c_str())) << log;
  EXPECT_TRUE(has(log, "wrote")) << log;

  // the control: a good reference is accepted and gives an RMSE
  const std::string good = dir() + "/ref_good";
  ASSERT_EQ(0, run(o + "--no-save-grid -o " + good + ".exr", &log)) << log;
  EXPECT_EQ(0, run(o + "--no-save-grid --reference " + good + ".exr -o " + good + "2.exr", &log));
  EXPECT_TRUE(has(log, "RMSE vs reference 0.0")) << log;
}

namespace {

// A progressive render (discovery, warm-up, probes) of a few passes on a
// tiny grid, checkpointed: the file the mutation tests start from.
RenderSettings ckpt_settings() {
  RenderSettings rs;
  rs.threads = 1;
  rs.grid_res = 2;  // a small grid: most mutants hit the film and counters
  rs.spp = 2;
  return rs;
}
const Scene &ckpt_scene() {
  static const Scene s = pntr_test::box_scene(6, 5, 1.0f, true);
  return s;
}
bool ckpt_renderer(Renderer &r) {
  return pntr_test::setup(r, ckpt_scene(),
                          pntr_test::analytic(2, 30.0f, Rgb(0.9f), 0.3f, ckpt_scene()),
                          ckpt_settings());
}
std::string read_all(const std::string &p) {
  std::string d;
  if (FILE *f = std::fopen(p.c_str(), "rb")) {
    char buf[4096];
    for (size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) d.append(buf, n);
    std::fclose(f);
  }
  return d;
}
void write_all(const std::string &p, const std::string &d) {
  FILE *f = std::fopen(p.c_str(), "wb");
  ASSERT_NE(nullptr, f);
  std::fwrite(d.data(), 1, d.size(), f);
  std::fclose(f);
}
std::string good_checkpoint() {
  Renderer r;
  if (!ckpt_renderer(r)) return "";
  r.set_image_passes(16);
  std::string err;
  for (int p = 0; p < 3; ++p) EXPECT_EQ(PNT_OK, r.render_pass(nullptr, nullptr)) << pnt_last_error_message();
  const std::string path = dir() + "/good.ckpt";
  EXPECT_EQ(PNT_OK, r.save_checkpoint(path)) << pnt_last_error_message();
  return read_all(path);
}
bool all_finite(const std::vector<float> &v) {
  for (float x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

}  // namespace

// Defect 18: once the checksum matched, nothing in a checkpoint was
// checked: mutants with a recomputed crc32 loaded and gave NaN images
// (weight 0 with passes in the image, NaN sums, indicator fractions of 2,
// ...). Every mutant must now be refused or give a finite image and AOVs.
TEST(Hardening3, CheckpointMutantsWithRecomputedChecksumNeverGiveNaN) {
  const std::string good = good_checkpoint();
  ASSERT_GT(good.size(), 64u);
  const std::string path = dir() + "/mutant.ckpt";
  uint64_t state = 0x9e3779b97f4a7c15ull;
  auto next = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return uint32_t(state >> 33);
  };
  const float f_special[] = {NAN, INFINITY, -INFINITY, -1.0f, 2.0f, 1e30f, -0.0f};
  const double d_special[] = {NAN, INFINITY, -INFINITY, -1.0, 0.0, 1e300, 0.5};
  // One renderer for all: a load is judged against its settings alone and
  // replaces the whole state when it succeeds.
  Renderer r;
  ASSERT_TRUE(ckpt_renderer(r));
  int accepted = 0, bad = 0;
  for (int m = 0; m < 1500; ++m) {
    std::string d = good;
    const size_t span = d.size() - 4 - 8;
    const size_t at = 8 + next() % span;
    switch (next() % 4) {
      case 0: d[at] = char(next()); break;
      case 1: if (at + 4 <= d.size() - 4) std::memcpy(&d[at], &f_special[next() % 7], 4); break;
      case 2: if (at + 8 <= d.size() - 4) std::memcpy(&d[at], &d_special[next() % 7], 8); break;
      default: d[at] = char(d[at] ^ (1 << (next() % 8))); break;
    }
    const uint32_t crc = uint32_t(crc32(0L, reinterpret_cast<const Bytef *>(d.data()), uInt(d.size() - 4)));
    std::memcpy(&d[d.size() - 4], &crc, 4);
    write_all(path, d);
    std::string err;
    if (r.load_checkpoint(path) != PNT_OK) continue;
    ++accepted;
    std::vector<float> img, a, b, c, e;
    r.image(&img);
    r.aov_evaluations(&a);
    r.aov_clamp_rate_last(&b);
    r.aov_clamp_rate_all(&c);
    r.aov_initial_path_last(&e);
    if (!all_finite(img) || !all_finite(a) || !all_finite(b) || !all_finite(c) || !all_finite(e)) {
      ++bad;
      ADD_FAILURE() << "mutant " << m << " (byte " << at << ") loaded and gives a non-finite image";
    }
  }
  std::printf("checkpoint mutants: %d of 1500 accepted, %d of them non-finite\n", accepted, bad);
  EXPECT_EQ(0, bad) << "of " << accepted << " accepted mutants";
}

namespace {

// d with its trailing crc32 recomputed (the checkpoint's own checksum).
std::string with_checkpoint_crc(std::string d) {
  const uint32_t crc = checkpoint_crc(d.data(), d.size() - 4);
  std::memcpy(&d[d.size() - 4], &crc, 4);
  return d;
}

}  // namespace

// Issue 19: checkpoints dumped the public pnt_schedule struct field by field,
// so any change to the schedule's bookkeeping broke them silently. Format 6
// holds the schedule's own versioned, checksummed state (pnt_schedule_save):
// it decodes to the renderer's schedule, a damaged state inside an intact
// checkpoint is refused by the core's checks, and a version-5 file is
// refused with a message that says why.
TEST(Hardening3, CheckpointStoresTheScheduleThroughItsOwnVersionedState) {
  const std::string good = good_checkpoint();
  ASSERT_GT(good.size(), 64u);
  CheckpointData c;
  std::string err;
  ASSERT_EQ(PNT_OK, decode_checkpoint(good, "good.ckpt", CheckpointExpect(), &c)) << pnt_last_error_message();
  ASSERT_EQ(c.schedule.substr(0, 8), "PNTSCHED");
  pnt_schedule *s = nullptr;
  ASSERT_EQ(pnt_schedule_load(c.schedule.data(), c.schedule.size(), &s), PNT_OK);
  EXPECT_EQ(pnt_schedule_passes(s), 3u);  // good_checkpoint renders 3 passes
  EXPECT_EQ(pnt_schedule_image_passes(s), 16u);
  pnt_schedule_destroy(s);
  // a flipped byte in the schedule's state, the checkpoint's crc made right
  const size_t at = good.find("PNTSCHED");
  ASSERT_NE(at, std::string::npos);
  std::string d = good;
  d[at + 16 + 68] = char(d[at + 16 + 68] ^ 1);  // its pass count (payload offset 68)
  EXPECT_NE(PNT_OK, decode_checkpoint(with_checkpoint_crc(d), "bad.ckpt", CheckpointExpect(), &c));
  err = pnt_last_error_message();
  EXPECT_NE(err.find("schedule"), std::string::npos) << err;
  // a version-5 checkpoint (the raw struct)
  d = good;
  const uint32_t v5 = 5;
  std::memcpy(&d[8], &v5, 4);
  EXPECT_NE(PNT_OK, decode_checkpoint(with_checkpoint_crc(d), "old.ckpt", CheckpointExpect(), &c));
  err = pnt_last_error_message();
  EXPECT_NE(err.find("version 5 is of an older pnt-render"), std::string::npos) << err;
  EXPECT_NE(err.find("reads version 6"), std::string::npos) << err;
}

namespace {

// One Gaussian blob in a corner of the unit box: the box centre is empty,
// so a fingerprint that samples the centre alone sees no density at all.
std::unique_ptr<Medium> corner_blob(float k, float g, const Scene &s, float amplitude = 1.0f) {
  pnt_medium pm{};
  pm.kind = PNT_MEDIUM_GAUSSIANS;
  for (int a = 0; a < 3; ++a) pm.box_min[a] = 0.0f, pm.box_max[a] = 1.0f;
  pm.gaussian_count = 1;
  pm.gaussians[0] = {{0.2f, 0.2f, 0.2f}, 0.03f, amplitude};  // exactly 0 at the centre
  std::unique_ptr<Medium> m;
  std::string err;
  EXPECT_EQ(PNT_OK, Medium::create_analytic(pm, k, Rgb(0.9f), g, s.boundary, &m)) << pnt_last_error_message();
  return m;
}

std::string fingerprint_of(const Scene &s, std::unique_ptr<Medium> m, const RenderSettings &rs) {
  Renderer r;
  return pntr_test::setup(r, s, std::move(m), rs) ? r.fingerprint() : "setup failed";
}

}  // namespace

// Defect 9: the fingerprint was a hand-kept list that left out the phase
// function's g and sampled the density only at the box centre, so --resume
// mixed two scenes' images (g 0.6 -> 0.0, --g 0.4 -> 0.9, --density-scale
// 20 -> 60 on a volume with an empty centre were all accepted). Now every
// field of the settings and scene is hashed by construction (fingerprint.h)
// and the medium by its data and a dense sampling.
TEST(Hardening3, FingerprintCoversEverySettingAndTheMediumData) {
  const Scene s = pntr_test::box_scene(6, 5, 1.0f, true);
  RenderSettings base;
  base.threads = 1;
  const std::string fp = fingerprint_of(s, corner_blob(20, 0.4f, s), base);
  // the medium: g, the density scale, the density data off the centre
  EXPECT_NE(fp, fingerprint_of(s, corner_blob(20, 0.9f, s), base)) << "g";
  EXPECT_NE(fp, fingerprint_of(s, corner_blob(20, 0.0f, s), base)) << "g";
  EXPECT_NE(fp, fingerprint_of(s, corner_blob(60, 0.4f, s), base)) << "density scale";
  EXPECT_NE(fp, fingerprint_of(s, corner_blob(20, 0.4f, s, 1.5f), base)) << "density data";
  // every setting that changes the image
  std::vector<std::pair<const char *, void (*)(RenderSettings &)>> changes = {
      {"initial", [](RenderSettings &r) { r.initial *= 2; }},
      {"delta", [](RenderSettings &r) { r.delta *= 2; }},
      {"delta_relative", [](RenderSettings &r) { r.delta_relative += 0.5f; }},
      {"max_majorant", [](RenderSettings &r) { r.max_majorant *= 2; }},
      {"grid_res", [](RenderSettings &r) { r.grid_res = 8; }},
      {"nee", [](RenderSettings &r) { r.nee = PNT_ESTIMATOR_TRACK_LENGTH; }},
      {"walk_on", [](RenderSettings &r) { r.walk_on = false; }},
      {"probe_rate", [](RenderSettings &r) { r.probe_rate = 0.5f; }},
      {"probe_decay", [](RenderSettings &r) { r.probe_decay = 2.0f; }},
      {"skip_first_pass", [](RenderSettings &r) { r.skip_first_pass = true; }},
      {"discovery", [](RenderSettings &r) { r.discovery = false; }},
      {"discovery_budget", [](RenderSettings &r) { r.discovery_budget = 4; }},
      {"warmup", [](RenderSettings &r) { r.warmup = false; }},
      {"spp", [](RenderSettings &r) { r.spp = 2; }},
      {"max_depth", [](RenderSettings &r) { r.max_depth = 3; }},
      {"seed", [](RenderSettings &r) { r.seed = 7; }},
      {"jitter", [](RenderSettings &r) { r.jitter = false; }},
      {"tracker", [](RenderSettings &r) { r.tracker = TrackerBackend::Scalar; }},
      {"mode", [](RenderSettings &r) { r.mode = MajorantMode::Fixed; }},
  };
  for (const auto &c : changes) {
    RenderSettings rs = base;
    c.second(rs);
    EXPECT_NE(fp, fingerprint_of(s, corner_blob(20, 0.4f, s), rs)) << c.first;
  }
  // the scene: a light, the camera
  Scene brighter = s;
  brighter.lights[1].L = Rgb(4.0f);
  EXPECT_NE(fp, fingerprint_of(brighter, corner_blob(20, 0.4f, brighter), base)) << "light";
  Scene wider = s;
  wider.fov = 30;
  EXPECT_NE(fp, fingerprint_of(wider, corner_blob(20, 0.4f, wider), base)) << "fov";
  // the negative control: what does not change the image keeps it
  RenderSettings more_threads = base;
  more_threads.threads = 3;
  more_threads.max_film_bytes /= 2;
  EXPECT_EQ(fp, fingerprint_of(s, corner_blob(20, 0.4f, s), more_threads));
}

// The same through the command line: a scene file whose medium's g changed
// (0.6 -> 0.0) is another scene for --resume.
TEST(Hardening3, CliResumeRefusesACheckpointOfAnotherScene) {
  auto scene = [&](const char *g) {
    const std::string p = dir() + "/resume_g.pbrt";
    FILE *f = std::fopen(p.c_str(), "wb");
    std::fprintf(f,
                 "Film \"rgb\" \"integer xresolution\" 8 \"integer yresolution\" 6\n"
                 "Camera \"perspective\"\nWorldBegin\nLightSource \"infinite\"\n"
                 "MakeNamedMedium \"m\" \"string type\" \"uniformgrid\" \"integer nx\" 2 "
                 "\"integer ny\" 2 \"integer nz\" 2 \"point3 p0\" [-1 -1 -1] \"point3 p1\" "
                 "[1 1 1] \"float density\" [0 0 0 0 0 0 0 4] \"float g\" %s\n"
                 "AttributeBegin\nMediumInterface \"m\" \"\"\nMaterial \"interface\"\n"
                 "Shape \"sphere\"\nAttributeEnd\n",
                 g);
    std::fclose(f);
    return p;
  };
  const std::string ck = dir() + "/resume_g.ckpt", out = " -o " + dir() + "/resume_g.exr";
  const std::string o = " --threads 1 --no-save-grid --checkpoint " + ck;
  std::string log;
  ASSERT_EQ(0, run(scene("0.6") + " --passes 2 --checkpoint-every 1" + o + out, &log)) << log;
  EXPECT_EQ(1, run(scene("0.0") + " --passes 4 --resume" + o + out, &log));
  EXPECT_TRUE(has(log, "another scene or settings")) << log;
  EXPECT_EQ(0, run(scene("0.6") + " --passes 4 --resume" + o + out, &log)) << log;  // the control
}

namespace {

// A progressive render of the built-in scene (a cloud) without discovery,
// on a coarse grid raised with a tiny delta, so its warm-up is long (8
// passes for 64: the cap); n image passes.
struct WarmRender {
  Renderer r;
  explicit WarmRender(uint64_t n) {
    Scene s = default_scene();
    s.width = 16;
    s.height = 12;
    RenderSettings rs;
    rs.threads = 1;
    rs.discovery = false;
    rs.grid_res = 2;
    rs.delta = 1e-4f;
    std::string err;
    EXPECT_EQ(PNT_OK, r.setup(s, rs)) << pnt_last_error_message();
    r.set_image_passes(n);
  }
  void until(uint64_t image_passes) {
    std::string err;
    while (r.image_passes() < image_passes) ASSERT_EQ(PNT_OK, r.render_pass(nullptr, nullptr)) << pnt_last_error_message();
  }
  void passes(uint64_t k) {
    std::string err;
    for (uint64_t i = 0; i < k; ++i) ASSERT_EQ(PNT_OK, r.render_pass(nullptr, nullptr)) << pnt_last_error_message();
  }
};

}  // namespace

// Defect 10: resuming with a larger --passes kept the checkpoint's warm-up
// cap (8 -> 64 passes: 1 warm-up pass instead of 8), so the image differed
// from an uninterrupted render. Now the new pass count is taken when the
// passes so far are those of a render of that count (the image then is
// bit-identical), and refused with a message when the old cap decided.
TEST(Hardening3, ResumeWithMorePassesEqualsUninterruptedOrIsRefused) {
  WarmRender full(64);
  full.until(64);
  ASSERT_GE(full.r.warmup_passes(), 5u) << "the scene must warm up for longer than 32/8 passes";
  std::printf("uninterrupted 64-pass render: %llu warm-up passes\n", (unsigned long long)full.r.warmup_passes());
  std::vector<float> want;
  full.r.image(&want);

  // interrupted after 2 passes of a 32-pass render (cap 4, still warming),
  // resumed for 64: what an uninterrupted 64-pass render does
  const std::string ck = dir() + "/more_passes.ckpt";
  std::string err;
  {
    WarmRender first(32);
    first.passes(2);
    ASSERT_EQ(PNT_OK, first.r.save_checkpoint(ck)) << pnt_last_error_message();
  }
  WarmRender resumed(64);
  ASSERT_EQ(PNT_OK, resumed.r.load_checkpoint(ck)) << pnt_last_error_message();
  ASSERT_EQ(PNT_OK, resumed.r.set_image_passes(64)) << pnt_last_error_message();
  resumed.until(64);
  std::vector<float> got;
  resumed.r.image(&got);
  EXPECT_EQ(full.r.warmup_passes(), resumed.r.warmup_passes());
  EXPECT_EQ(want, got);  // bit-identical

  // a finished 8-pass render (its warm-up stopped at the cap of 1): 64
  // cannot be continued from it, and says so; 8 can
  {
    WarmRender eight(8);
    eight.until(8);
    ASSERT_EQ(1u, eight.r.warmup_passes());
    ASSERT_EQ(PNT_OK, eight.r.save_checkpoint(ck)) << pnt_last_error_message();
  }
  WarmRender again(64);
  ASSERT_EQ(PNT_OK, again.r.load_checkpoint(ck)) << pnt_last_error_message();
  EXPECT_NE(PNT_OK, again.r.set_image_passes(64));
  err = pnt_last_error_message();
  EXPECT_TRUE(has(err, "--passes 64") && has(err, "uninterrupted")) << err;
  EXPECT_EQ(PNT_OK, again.r.set_image_passes(8)) << pnt_last_error_message();
}

TEST(Hardening3, CliResumeWithMorePassesAfterTheCapIsRefused) {
  const std::string ck = dir() + "/cli_more.ckpt";
  const std::string o = "--default --width 8 --height 6 --threads 1 --no-save-grid --no-discovery "
                        "--checkpoint " + ck + " -o " + dir() + "/cli_more.exr";
  std::string log;
  ASSERT_EQ(0, run(o + " --passes 8 --checkpoint-every 1", &log)) << log;
  EXPECT_EQ(1, run(o + " --passes 64 --resume", &log));
  EXPECT_TRUE(has(log, "uninterrupted")) << log;
}
