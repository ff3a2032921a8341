// SPDX-License-Identifier: Apache-2.0
// fuzz_cli.cc — libFuzzer target: pnt-render's command-line parser
// (adapters/render/src/options.cpp, parse_command_line). The input is an
// argv: its bytes split at '\0' into at most 64 arguments after
// "pnt-render". The parser must return, never exit, crash or throw.
// Invariants besides "no crash, no sanitizer report, no leak, no hang":
//   - a refused command line comes with a non-empty message;
//   - an accepted one holds only values the option table allows: sizes in
//     [0, kMaxImageSide] (0: the scene's), integer counts >= 1 where they
//     were given, floats finite and in their documented ranges.
#include "options.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "fuzz_input.h"  // FUZZ_CHECK: an invariant failure aborts

namespace {

bool in(float v, float lo, float hi) { return v >= lo && v <= hi; }

void check_accepted(const pntr::CliOptions &o) {
  const pntr::RenderSettings &r = o.rs;
  FUZZ_CHECK(o.width >= 0 && o.width <= pntr::kMaxImageSide && o.height >= 0 &&
                o.height <= pntr::kMaxImageSide,
            "image %d x %d", o.width, o.height);
  FUZZ_CHECK(o.max_depth >= -1 && o.max_depth <= 100000, "max depth %d", o.max_depth);
  FUZZ_CHECK(r.spp >= 1 && r.spp <= 65536 && r.threads >= 0 && r.threads <= 1024 &&
                r.grid_res >= 1 && r.grid_res <= 1024,
            "spp %d threads %d grid %u", r.spp, r.threads, r.grid_res);
  FUZZ_CHECK(in(o.density_scale, 0, 3e38f) && in(o.albedo, 0, 1) && in(o.g, -0.9999f, 0.9999f) &&
                in(o.exposure, -100, 100),
            "volume or exposure value out of range");
  FUZZ_CHECK(in(r.initial, 1e-30f, 3e38f) && in(r.delta, 0, 3e38f) &&
                in(r.delta_relative, 0, 3e38f) && in(r.max_majorant, 1e-30f, 3e38f) &&
                in(r.constant, 1e-30f, 3e38f) && in(r.probe_rate, 0, 3e38f) &&
                in(r.probe_decay, 0, 3e38f),
            "majorant setting out of range");
  FUZZ_CHECK(r.discovery_budget >= 0 && std::isfinite(r.discovery_budget) &&
                o.time_budget >= 0 && std::isfinite(o.time_budget) && r.max_film_bytes > 0,
            "budget out of range");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  std::vector<std::string> args{"pnt-render"};
  std::string cur;
  for (size_t i = 0; i < size && args.size() <= 64; ++i) {
    if (data[i] == 0) {
      args.push_back(cur);
      cur.clear();
    } else {
      cur.push_back(char(data[i]));
    }
  }
  if (!cur.empty() && args.size() <= 64) args.push_back(cur);
  std::vector<char *> argv;
  for (std::string &a : args) argv.push_back(&a[0]);
  argv.push_back(nullptr);
  pntr::CliOptions o;
  pnt_clear_last_error();
  if (pntr::parse_command_line(int(args.size()), argv.data(), &o) == PNT_OK) {
    FUZZ_CHECK(pnt_last_error_message()[0] == '\0', "accepted with a message: %s",
               pnt_last_error_message());
    check_accepted(o);
  } else {
    FUZZ_CHECK(pnt_last_error_message()[0] != '\0', "refused without a message");
  }
  static const bool once = [] {  // --help is built from the same table
    FUZZ_CHECK(!pntr::usage_text().empty(), "empty usage text");
    return true;
  }();
  (void)once;
  return 0;
}
