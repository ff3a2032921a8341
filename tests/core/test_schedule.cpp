// SPDX-License-Identifier: Apache-2.0
// pnt_schedule: discovery rounds (doubling points, budget, stop when nothing
// new is found), the warm-up rule (a prefix, decided from earlier passes only,
// capped), pass weights by samples, and argument checks.
#include <pnt/pnt.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "crc32_reference.h"

namespace {

// Owns one pnt_schedule; init() replaces it (pnt_schedule_create).
struct Sched {
  pnt_schedule *p = nullptr;
  Sched() = default;
  Sched(const Sched &) = delete;
  Sched &operator=(const Sched &) = delete;
  ~Sched() { pnt_schedule_destroy(p); }
  pnt_status init(const pnt_schedule_desc *d, uint64_t n) {
    pnt_schedule *q = nullptr;
    const pnt_status st = pnt_schedule_create(d, n, &q);
    if (st == PNT_OK) pnt_schedule_destroy(p), p = q;
    return st;
  }
  operator pnt_schedule *() const { return p; }
};

// The state as bytes (pnt_schedule_save), to compare before and after.
std::string state_of(const pnt_schedule *s) {
  std::string b(size_t(pnt_schedule_state_size(s)), '\0');
  uint64_t n = 0;
  EXPECT_EQ(pnt_schedule_save(s, &b[0], b.size(), &n), PNT_OK);
  return b;
}

pnt_pass_stats stats(uint64_t evals, uint64_t clamps, double fraction) {
  pnt_pass_stats s{};
  s.evaluations = evals;
  s.clamps = clamps;
  s.path_length = 1.0;
  s.initial_path_length = fraction;
  s.initial_path_fraction = fraction;
  return s;
}

TEST(Schedule, DefaultsAndValidation) {
  pnt_schedule_desc d;
  pnt_schedule_desc_init(&d);
  EXPECT_EQ(d.discovery_rounds, 4u);
  EXPECT_EQ(d.warmup, 1);
  EXPECT_DOUBLE_EQ(d.warmup_max_share, 0.125);
  EXPECT_DOUBLE_EQ(d.settle_clamp_rate, 1e-2);
  EXPECT_DOUBLE_EQ(d.settle_fraction_change, 0.1);
  Sched s;
  EXPECT_EQ(s.init(&d, 64), PNT_OK);
  EXPECT_EQ(pnt_schedule_create(&d, 64, nullptr), PNT_ERROR_INVALID_ARGUMENT);
  d.warmup_max_share = 1.5;
  EXPECT_EQ(s.init(&d, 64), PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(pnt_last_error_message()).find("warmup_max_share"), std::string::npos);
  pnt_schedule_desc_init(&d);
  d.settle_clamp_rate = -1;
  EXPECT_EQ(s.init(&d, 64), PNT_ERROR_INVALID_ARGUMENT);
  d.settle_clamp_rate = NAN;
  EXPECT_EQ(s.init(&d, 64), PNT_ERROR_INVALID_ARGUMENT);
}

TEST(Schedule, DiscoveryDoublesPointsAndStopsAtTheBudgetOrWhenNothingIsFound) {
  pnt_schedule_desc d;
  pnt_schedule_desc_init(&d);
  d.discovery_budget = 1000;
  Sched s;
  ASSERT_EQ(s.init(&d, 64), PNT_OK);
  ASSERT_TRUE(pnt_schedule_discovering(s));
  EXPECT_EQ(pnt_schedule_discovery_points(s), 1u);
  pnt_pass_stats r = stats(100, 10, 1.0);
  pnt_schedule_end_round(s, &r);
  ASSERT_TRUE(pnt_schedule_discovering(s));  // 100 + 2 x 100 <= 1000
  EXPECT_EQ(pnt_schedule_discovery_points(s), 2u);
  r = stats(200, 5, 0.8);
  pnt_schedule_end_round(s, &r);
  ASSERT_TRUE(pnt_schedule_discovering(s));  // 300 + 400 <= 1000
  EXPECT_EQ(pnt_schedule_discovery_points(s), 4u);
  r = stats(400, 2, 0.79);
  pnt_schedule_end_round(s, &r);
  EXPECT_FALSE(pnt_schedule_discovering(s));  // 700 + 800 > 1000
  EXPECT_EQ(pnt_schedule_rounds(s), 3u);
  EXPECT_DOUBLE_EQ(pnt_schedule_discovery_evaluations(s), 700.0);

  ASSERT_EQ(s.init(&d, 64), PNT_OK);  // a round that finds nothing
  r = stats(100, 0, 1.0);
  pnt_schedule_end_round(s, &r);
  EXPECT_FALSE(pnt_schedule_discovering(s));

  d.discovery_rounds = 0;  // the paper's method: none
  ASSERT_EQ(s.init(&d, 64), PNT_OK);
  EXPECT_FALSE(pnt_schedule_discovering(s));
}

TEST(Schedule, WarmupIsAPrefixEndedByTheFirstSettledPass) {
  pnt_schedule_desc d;
  pnt_schedule_desc_init(&d);
  d.discovery_rounds = 0;
  Sched s;
  ASSERT_EQ(s.init(&d, 64), PNT_OK);
  // pass 0: no history -> warm-up; its indicator has no previous value
  EXPECT_EQ(pnt_schedule_pass_weight(s, 4.0), 0.0);
  pnt_pass_stats p = stats(1000, 0, 1.0);
  pnt_schedule_end_pass(s, &p, 4.0);
  // pass 1: indicator fell 1.0 -> 0.5: not settled
  EXPECT_EQ(pnt_schedule_pass_weight(s, 4.0), 0.0);
  p = stats(1000, 0, 0.5);
  pnt_schedule_end_pass(s, &p, 4.0);
  // pass 2: still warm-up (pass 1 was not settled); pass 2 settles
  EXPECT_EQ(pnt_schedule_pass_weight(s, 4.0), 0.0);
  p = stats(1000, 1, 0.49);
  pnt_schedule_end_pass(s, &p, 4.0);
  // pass 3 enters, and from now on every pass, whatever its statistics
  EXPECT_EQ(pnt_schedule_pass_weight(s, 4.0), 4.0);
  p = stats(1000, 900, 0.1);
  pnt_schedule_end_pass(s, &p, 4.0);
  EXPECT_EQ(pnt_schedule_pass_weight(s, 2.0), 2.0);
  EXPECT_EQ(pnt_schedule_warmup_passes(s), 3u);
  EXPECT_EQ(pnt_schedule_entered_passes(s), 1u);
  EXPECT_DOUBLE_EQ(pnt_schedule_entered_samples(s), 4.0);
}

TEST(Schedule, WarmupNeverExceedsItsShareAndOffMeansEveryPassEnters) {
  pnt_schedule_desc d;
  pnt_schedule_desc_init(&d);
  d.discovery_rounds = 0;
  Sched s;
  ASSERT_EQ(s.init(&d, 64), PNT_OK);  // cap floor(0.125 * 64) = 8
  for (int k = 0; k < 80 && !pnt_schedule_done(s); ++k) {
    pnt_pass_stats p = stats(1000, 500, 1.0 - 0.01 * k);  // never settles
    pnt_schedule_end_pass(s, &p, 1.0);
  }
  EXPECT_EQ(pnt_schedule_warmup_passes(s), 8u);
  EXPECT_EQ(pnt_schedule_entered_passes(s), 64u);
  EXPECT_TRUE(pnt_schedule_done(s));

  ASSERT_EQ(s.init(&d, 4), PNT_OK);  // cap floor(0.5) = 0
  EXPECT_EQ(pnt_schedule_pass_weight(s, 1.0), 1.0);

  d.warmup = 0;
  ASSERT_EQ(s.init(&d, 64), PNT_OK);
  EXPECT_EQ(pnt_schedule_pass_weight(s, 1.0), 1.0);
}

TEST(Schedule, ASettledLastDiscoveryRoundSkipsWarmup) {
  pnt_schedule_desc d;
  pnt_schedule_desc_init(&d);
  d.discovery_budget = 1e9;
  Sched s;
  ASSERT_EQ(s.init(&d, 64), PNT_OK);
  pnt_pass_stats r = stats(100, 50, 0.3);
  pnt_schedule_end_round(s, &r);
  r = stats(200, 0, 0.299);  // nothing new, indicator flat and low
  pnt_schedule_end_round(s, &r);
  EXPECT_FALSE(pnt_schedule_discovering(s));
  EXPECT_EQ(pnt_schedule_pass_weight(s, 1.0), 1.0);
}

// Issue 17: a flat indicator with most of the path in unobserved cells (a
// fine grid whose cells get almost no tentative points) is not settled.
TEST(Schedule, FlatIndicatorOverMostlyUnobservedPathIsNotSettled) {
  pnt_schedule_desc d;
  pnt_schedule_desc_init(&d);
  d.discovery_budget = 1e9;
  Sched s;
  ASSERT_EQ(s.init(&d, 64), PNT_OK);
  pnt_pass_stats r = stats(100, 50, 0.67);
  pnt_schedule_end_round(s, &r);
  r = stats(200, 1, 0.66);  // flat, but two thirds of the path unobserved
  pnt_schedule_end_round(s, &r);
  EXPECT_TRUE(pnt_schedule_warming(s));  // not settled
  EXPECT_EQ(pnt_schedule_pass_weight(s, 1.0), 0.0);  // warm-up
  pnt_pass_stats p = stats(1000, 0, 0.65);
  pnt_schedule_end_pass(s, &p, 1.0);
  EXPECT_EQ(pnt_schedule_pass_weight(s, 1.0), 0.0);
  p = stats(1000, 0, 0.45);  // observed now: falls below 1/2 ...
  pnt_schedule_end_pass(s, &p, 1.0);
  p = stats(1000, 0, 0.44);  // ... and stays flat: settled
  pnt_schedule_end_pass(s, &p, 1.0);
  EXPECT_EQ(pnt_schedule_pass_weight(s, 1.0), 1.0);
}

// Issue 22, defect 22: warmup_max_share = 1 with image_passes = UINT64_MAX
// converted 2^64 to uint64_t (undefined; cap 0 in Release, so warm-up was
// skipped); the cap is now image_passes itself.
TEST(Schedule, FullWarmupShareWithUint64MaxPassesKeepsTheCap) {
  pnt_schedule_desc d;
  pnt_schedule_desc_init(&d);
  d.warmup_max_share = 1.0;
  Sched s;
  ASSERT_EQ(s.init(&d, UINT64_MAX), PNT_OK);
  pnt_pass_stats p = stats(100, 50, 1.0);  // not settled: warm-up goes on
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(pnt_schedule_pass_weight(s, 1.0), 0.0) << "pass " << i;
    ASSERT_EQ(pnt_schedule_end_pass(s, &p, 1.0), PNT_OK);
  }
  EXPECT_EQ(pnt_schedule_warmup_passes(s), 3u);
  d.warmup_max_share = 0.5;  // a cap of 2^63, also in range
  ASSERT_EQ(s.init(&d, UINT64_MAX), PNT_OK);
  EXPECT_EQ(pnt_schedule_pass_weight(s, 1.0), 0.0);
}

// Issue 22, defect 22: NaN, negative or infinite samples were accepted and
// made entered_samples NaN; now INVALID_ARGUMENT and nothing changed.
TEST(Schedule, NanOrNegativeSamplesAreRejected) {
  pnt_schedule_desc d;
  pnt_schedule_desc_init(&d);
  d.warmup = 0;  // every pass enters: bad samples would reach the total
  Sched s;
  ASSERT_EQ(s.init(&d, 8), PNT_OK);
  pnt_pass_stats p = stats(100, 0, 1.0);
  ASSERT_EQ(pnt_schedule_end_pass(s, &p, 2.0), PNT_OK);
  for (double bad : {std::nan(""), -1.0, -0.5, double(INFINITY), -double(INFINITY)}) {
    const std::string before = state_of(s);
    EXPECT_EQ(pnt_schedule_end_pass(s, &p, bad), PNT_ERROR_INVALID_ARGUMENT) << bad;
    EXPECT_NE(std::string(pnt_last_error_message()).find("samples"), std::string::npos);
    EXPECT_EQ(before, state_of(s)) << bad;
    EXPECT_EQ(pnt_schedule_pass_weight(s, bad), 0.0) << bad;
  }
  EXPECT_EQ(pnt_schedule_entered_passes(s), 1u);
  EXPECT_EQ(pnt_schedule_entered_samples(s), 2.0);
  EXPECT_EQ(pnt_schedule_end_pass(nullptr, &p, 1.0), PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pnt_schedule_end_pass(s, nullptr, 0.0), PNT_OK);  // stats optional, 0 samples legal
  EXPECT_EQ(pnt_schedule_entered_samples(s), 2.0);
}

// ---- Decisions recorded before the schedule became opaque ---------------

// One case of data/schedule_decisions.txt (schedule_decisions_gen.c).
struct Step {
  char kind;  // 'R' discovery round, 'P' image pass
  pnt_pass_stats st;
  double samples;
  int discovering, done;  // asked before the step
  uint32_t points;
  double weight;
  uint32_t rounds;  // after it
  uint64_t passes, warmup, entered;
  double entered_samples;
  int warming;
};
struct Case {
  std::string name;
  pnt_schedule_desc desc;
  uint64_t n;
  std::vector<Step> steps;
};

std::vector<Case> recorded_cases() {
  std::ifstream in(PNT_SCHEDULE_DECISIONS);
  EXPECT_TRUE(in.good()) << PNT_SCHEDULE_DECISIONS;
  std::vector<Case> cases;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream l(line);
    std::string tag, bar;
    l >> tag;
    if (tag == "case") {
      Case c;
      pnt_schedule_desc_init(&c.desc);
      l >> c.name >> c.desc.discovery_rounds >> c.desc.discovery_budget >> c.desc.warmup >>
          c.desc.warmup_max_share >> c.desc.settle_clamp_rate >> c.desc.settle_fraction_change >>
          c.n;
      cases.push_back(c);
    } else if (tag == "step") {
      Step t{};
      double f = 0;
      l >> t.kind >> t.st.evaluations >> t.st.clamps >> f >> t.samples >> bar >> t.discovering >>
          t.points >> t.weight >> t.done >> bar >> t.rounds >> t.passes >> t.warmup >> t.entered >>
          t.entered_samples >> t.warming;
      t.st.path_length = 1000.0;
      t.st.initial_path_length = f * 1000.0;
      t.st.initial_path_fraction = f;
      EXPECT_FALSE(l.fail()) << line;
      cases.back().steps.push_back(t);
    }
  }
  return cases;
}

// Replays a case; restore: replace the schedule by its saved-and-loaded
// copy before every step (a checkpoint at every step).
void replay(const Case &c, bool restore) {
  Sched s;
  ASSERT_EQ(s.init(&c.desc, c.n), PNT_OK) << c.name;
  for (size_t k = 0; k < c.steps.size(); ++k) {
    const Step &t = c.steps[k];
    if (restore) {
      const std::string b = state_of(s);
      pnt_schedule *q = nullptr;
      ASSERT_EQ(pnt_schedule_load(b.data(), b.size(), &q), PNT_OK) << pnt_last_error_message();
      pnt_schedule_destroy(s.p);
      s.p = q;
    }
    const std::string at = c.name + " step " + std::to_string(k);
    ASSERT_EQ(pnt_schedule_discovering(s), t.discovering) << at;
    EXPECT_EQ(pnt_schedule_done(s), t.done) << at;
    EXPECT_EQ(pnt_schedule_discovery_points(s), t.points) << at;
    EXPECT_EQ(pnt_schedule_pass_weight(s, t.samples), t.weight) << at;
    if (t.kind == 'R') pnt_schedule_end_round(s, &t.st);
    else ASSERT_EQ(pnt_schedule_end_pass(s, &t.st, t.samples), PNT_OK) << at;
    EXPECT_EQ(pnt_schedule_rounds(s), t.rounds) << at;
    EXPECT_EQ(pnt_schedule_passes(s), t.passes) << at;
    EXPECT_EQ(pnt_schedule_warmup_passes(s), t.warmup) << at;
    EXPECT_EQ(pnt_schedule_entered_passes(s), t.entered) << at;
    EXPECT_EQ(pnt_schedule_entered_samples(s), t.entered_samples) << at;
    EXPECT_EQ(pnt_schedule_warming(s), t.warming) << at;
  }
  // the driver stopped here: discovery over, and done (or 40 open-ended passes)
  EXPECT_FALSE(pnt_schedule_discovering(s)) << c.name;
  if (c.n) {
    EXPECT_TRUE(pnt_schedule_done(s)) << c.name;
  }
}

// Issue 19: the schedule became opaque (ABI 2) as a pure refactor. Its
// decisions and counters on 51 fixed sequences of pass statistics equal
// those recorded with the public-struct schedule before the change.
TEST(Schedule, DecisionsEqualTheRecordedOnes) {
  const std::vector<Case> cases = recorded_cases();
  ASSERT_EQ(cases.size(), 51u);
  for (const Case &c : cases) replay(c, false);
}

// Issue 19: a schedule saved and loaded before every step decides exactly
// as the uninterrupted one (what a resumed render needs).
TEST(Schedule, SavedAndLoadedAtEveryStepDecidesTheSame) {
  for (const Case &c : recorded_cases()) replay(c, true);
}

// ---- Save and load -------------------------------------------------------

std::string with_crc(std::string b) {
  test_set_trailing_crc(reinterpret_cast<unsigned char *>(&b[0]), b.size());
  return b;
}

// A schedule in the middle of its warm-up, with every field non-zero.
void mid_warmup(Sched *s) {
  pnt_schedule_desc d;
  pnt_schedule_desc_init(&d);
  d.discovery_budget = 1e9;
  ASSERT_EQ(s->init(&d, 64), PNT_OK);
  pnt_pass_stats r = stats(100, 50, 0.9);
  pnt_schedule_end_round(*s, &r);
  r = stats(200, 40, 0.7);
  pnt_schedule_end_round(*s, &r);
  pnt_pass_stats p = stats(1000, 30, 0.5);
  ASSERT_EQ(pnt_schedule_end_pass(*s, &p, 2.0), PNT_OK);
}

pnt_status load_status(const std::string &b) {
  pnt_schedule *sentinel = reinterpret_cast<pnt_schedule *>(&sentinel);
  pnt_schedule *q = sentinel;
  const pnt_status st = pnt_schedule_load(b.data(), b.size(), &q);
  if (st == PNT_OK) pnt_schedule_destroy(q);
  else EXPECT_EQ(q, sentinel) << "a refused load set *out";
  return st;
}

// Issue 19: the schedule's state is versioned bytes; a damaged, truncated,
// longer, newer or crafted buffer is refused with a status and a message,
// and nothing is created.
TEST(Schedule, LoadRefusesDamagedTruncatedNewerOrCraftedStates) {
  Sched s;
  mid_warmup(&s);
  const std::string good = state_of(s);
  ASSERT_EQ(good.size(), pnt_schedule_state_size(s));
  ASSERT_EQ(good.substr(0, 8), "PNTSCHED");
  EXPECT_EQ(load_status(good), PNT_OK);
  for (size_t n = 0; n < good.size(); ++n)
    EXPECT_EQ(load_status(good.substr(0, n)), PNT_ERROR_CORRUPT_DATA) << "length " << n;
  EXPECT_EQ(load_status(good + '\0'), PNT_ERROR_CORRUPT_DATA);
  for (size_t i = 0; i < good.size(); ++i) {  // any flipped bit: magic, length or checksum
    std::string b = good;
    b[i] = char(b[i] ^ 0x10);
    EXPECT_NE(load_status(b), PNT_OK) << "byte " << i;
  }
  std::string newer = good;
  newer[8] = 2;  // format version 2
  EXPECT_EQ(load_status(with_crc(newer)), PNT_ERROR_UNSUPPORTED_VERSION);
  EXPECT_NE(std::string(pnt_last_error_message()).find("newer"), std::string::npos);
  newer[8] = 0;
  EXPECT_EQ(load_status(with_crc(newer)), PNT_ERROR_CORRUPT_DATA);
  // crafted with a right checksum: offsets into the version-1 payload (16 + ...)
  auto crafted = [&](size_t at, uint8_t v) {
    std::string b = good;
    b[16 + at] = char(v);
    return load_status(with_crc(b));
  };
  EXPECT_EQ(crafted(100, 2), PNT_ERROR_CORRUPT_DATA);     // warming 2
  EXPECT_NE(std::string(pnt_last_error_message()).find("flag"), std::string::npos);
  EXPECT_EQ(crafted(0, 1), PNT_ERROR_CORRUPT_DATA);       // 1 round allowed, 2 done
  EXPECT_EQ(crafted(12, 2), PNT_ERROR_CORRUPT_DATA);      // warmup 2
  EXPECT_EQ(crafted(23, 0x7F), PNT_ERROR_CORRUPT_DATA);   // warmup_max_share NaN
  EXPECT_EQ(crafted(119, 0x7F), PNT_ERROR_CORRUPT_DATA);  // last fraction huge
  EXPECT_EQ(crafted(76, 7), PNT_ERROR_CORRUPT_DATA);      // warm-up passes > passes
  EXPECT_EQ(load_status(std::string()), PNT_ERROR_CORRUPT_DATA);
  pnt_schedule *q = nullptr;
  EXPECT_EQ(pnt_schedule_load(nullptr, 10, &q), PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pnt_schedule_load(good.data(), good.size(), nullptr), PNT_ERROR_INVALID_ARGUMENT);
}

TEST(Schedule, SaveIntoATooSmallBufferSaysTheSizeAndWritesNothing) {
  Sched s;
  mid_warmup(&s);
  const uint64_t need = pnt_schedule_state_size(s);
  std::string b(size_t(need) - 1, 'x');
  uint64_t written = 0;
  EXPECT_EQ(pnt_schedule_save(s, &b[0], b.size(), &written), PNT_ERROR_TOO_LARGE);
  EXPECT_EQ(written, need);
  EXPECT_EQ(b, std::string(size_t(need) - 1, 'x'));
  EXPECT_EQ(pnt_schedule_save(nullptr, &b[0], b.size(), &written), PNT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pnt_schedule_state_size(nullptr), 0u);
}

// ---- The image-pass count -------------------------------------------------

// Renders `count` passes that never settle on a schedule of n passes.
void warm_passes(Sched *s, uint64_t n, int count) {
  pnt_schedule_desc d;
  pnt_schedule_desc_init(&d);
  d.discovery_rounds = 0;
  ASSERT_EQ(s->init(&d, n), PNT_OK);
  pnt_pass_stats p = stats(100, 50, 0.9);
  for (int i = 0; i < count; ++i) ASSERT_EQ(pnt_schedule_end_pass(*s, &p, 1.0), PNT_OK);
}

// Issue 19: the image-pass count has a setter (pnt-render wrote the struct's
// field). After passes it takes only an N whose warm-up cap decides those
// passes the same way; else MISMATCH and nothing changed.
TEST(Schedule, SetImagePassesTakesOnlyAnNThatDecidesThePassesSoFarTheSame) {
  Sched s;
  warm_passes(&s, 64, 0);  // before any pass: anything
  EXPECT_EQ(pnt_schedule_set_image_passes(s, 8), PNT_OK);
  EXPECT_EQ(pnt_schedule_image_passes(s), 8u);
  EXPECT_EQ(pnt_schedule_set_image_passes(nullptr, 8), PNT_ERROR_INVALID_ARGUMENT);

  warm_passes(&s, 64, 3);  // cap 8, 3 warm-up passes, still warming
  EXPECT_EQ(pnt_schedule_set_image_passes(s, 32), PNT_OK);  // cap 4 >= 3
  EXPECT_TRUE(pnt_schedule_warming(s));
  const std::string before = state_of(s);
  EXPECT_EQ(pnt_schedule_set_image_passes(s, 16), PNT_ERROR_MISMATCH);  // cap 2 < 3
  EXPECT_NE(std::string(pnt_last_error_message()).find("still running"), std::string::npos);
  EXPECT_EQ(before, state_of(s));
  EXPECT_EQ(pnt_schedule_set_image_passes(s, 24), PNT_OK);  // cap 3 = 3: warm-up ends now
  EXPECT_FALSE(pnt_schedule_warming(s));
  EXPECT_EQ(pnt_schedule_pass_weight(s, 1.0), 1.0);

  warm_passes(&s, 16, 3);  // cap 2: ended at its cap after 2
  EXPECT_FALSE(pnt_schedule_warming(s));
  EXPECT_EQ(pnt_schedule_warmup_passes(s), 2u);
  EXPECT_EQ(pnt_schedule_set_image_passes(s, 23), PNT_OK);  // cap 2 as well
  EXPECT_EQ(pnt_schedule_set_image_passes(s, 64), PNT_ERROR_MISMATCH);  // cap 8
  EXPECT_NE(std::string(pnt_last_error_message()).find("stopped at its cap"), std::string::npos);
  EXPECT_EQ(pnt_schedule_image_passes(s), 23u);

  // a warm-up that settled: any cap that allows its passes
  pnt_schedule_desc d;
  pnt_schedule_desc_init(&d);
  d.discovery_rounds = 0;
  ASSERT_EQ(s.init(&d, 64), PNT_OK);
  pnt_pass_stats p = stats(100, 50, 0.9);
  ASSERT_EQ(pnt_schedule_end_pass(s, &p, 1.0), PNT_OK);
  p = stats(1000, 0, 0.3);
  ASSERT_EQ(pnt_schedule_end_pass(s, &p, 1.0), PNT_OK);
  p = stats(1000, 0, 0.3);
  ASSERT_EQ(pnt_schedule_end_pass(s, &p, 1.0), PNT_OK);  // settled after 3 warm-up passes
  ASSERT_FALSE(pnt_schedule_warming(s));
  ASSERT_EQ(pnt_schedule_warmup_passes(s), 3u);
  EXPECT_EQ(pnt_schedule_set_image_passes(s, 1000), PNT_OK);
  EXPECT_EQ(pnt_schedule_set_image_passes(s, 24), PNT_OK);   // cap 3
  EXPECT_EQ(pnt_schedule_set_image_passes(s, 16), PNT_ERROR_MISMATCH);  // cap 2
  EXPECT_NE(std::string(pnt_last_error_message()).find("settled"), std::string::npos);
}

}  // namespace
