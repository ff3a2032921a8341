/* SPDX-License-Identifier: Apache-2.0 */
// options.h — pnt-render's command line: one table of options (name, value
// name, help, what it sets), from which both the parser and --help come.
// Defaults live in RenderSettings / pnt_grid_desc_init and CliOptions below;
// --help prints them from there, never from a copy.
#ifndef PNT_RENDER_OPTIONS_H
#define PNT_RENDER_OPTIONS_H

#include "render.h"

#include <cstdint>
#include <string>

namespace pntr {

// Everything the command line sets besides RenderSettings.
struct CliOptions {
  RenderSettings rs;
  std::string scene_file, output, stats_file, reference, checkpoint, load_grid;
  std::string volume, grid_name = "density";
  float density_scale = 20.0f, albedo = 0.95f, g = 0.4f, exposure = 0.0f;
  int width = 0, height = 0, max_depth = -1;
  uint64_t passes = 0, evals_budget = 0, checkpoint_every = 0;
  double time_budget = 0;
  bool use_default = false, aov = false, intermediate = false, resume = false, quiet = false,
       strict = false, save_grid = true, help = false;
};

// Exit codes of pnt-render.
enum ExitCode {
  kExitOk = 0,
  kExitError = 1,     // bad scene, render, output or checkpoint failure
  kExitUsage = 2,     // bad command line
  kExitInterrupted = 130
};

// Parses argv into *o. False with a message in *err on an unknown option, a
// missing or bad value, or a second scene file.
// INVALID_ARGUMENT with the message in pnt_last_error_message() for a bad
// command line (never exits).
pnt_status parse_command_line(int argc, char **argv, CliOptions *o);

// The --help text, generated from the option table with its defaults.
std::string usage_text();

}  // namespace pntr

#endif
