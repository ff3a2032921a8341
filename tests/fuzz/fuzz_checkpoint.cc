// SPDX-License-Identifier: Apache-2.0
// fuzz_checkpoint.cc — libFuzzer target: pnt-render's checkpoint reader
// (adapters/render/src/checkpoint_io.cpp). The input is a checkpoint
// WITHOUT its 8-byte magic and its trailing crc32: the harness adds both,
// the crc computed over the bytes, so every mutation gets past the checksum
// and reaches the fields (a random crc would stop ~all inputs there).
// Each file is decoded with no expectations and with the expectations of
// a render of its own size and an spp from the first byte.
// Invariants besides "no crash, no sanitizer report, no leak, no hang":
//   - a refused file comes with a "name: ..." message;
//   - an accepted file gives what the renderer computes from it finite:
//     the image (sum / weight, or the last pass), the AOVs (evaluations per
//     pass, clamp rates in [0, 1]), the indicator in [0, 1];
//   - encoding the decoded data gives the same bytes back (nothing is
//     accepted that the writer could not have written).
#include "checkpoint_io.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "fuzz_input.h"  // FUZZ_CHECK: an invariant failure aborts

namespace {

void check_accepted(const pntr::CheckpointData &c, const std::string &file) {
  const size_t px = size_t(c.width) * c.height;
  FUZZ_CHECK(c.sum.size() == 3 * px && c.last.size() == 3 * px && c.evals.size() == px &&
                 c.last_initial.size() == px,
             "buffer sizes do not match %u x %u", c.width, c.height);
  for (size_t i = 0; i < 3 * px; ++i) {  // Renderer::image
    const float v = c.weight_sum > 0 ? float(c.sum[i] * (1.0 / c.weight_sum)) : c.last[i];
    FUZZ_CHECK(std::isfinite(v), "image value %zu not finite", i);
  }
  for (size_t i = 0; i < px; ++i) {  // the AOVs
    const float ev = c.passes ? float(double(c.evals[i]) / double(c.passes)) : 0.0f;
    const float all = c.evals[i] ? float(double(c.exceeded[i]) / double(c.evals[i])) : 0.0f;
    const float last = c.last_evals[i] ? float(c.last_exceeded[i]) / float(c.last_evals[i]) : 0.0f;
    FUZZ_CHECK(std::isfinite(ev) && all >= 0 && all <= 1 && last >= 0 && last <= 1 &&
                   c.last_initial[i] >= 0 && c.last_initial[i] <= 1,
               "AOV of pixel %zu out of range", i);
  }
  for (double f : c.indicator) FUZZ_CHECK(f >= 0 && f <= 1, "indicator %g", f);
  FUZZ_CHECK(pntr::encode_checkpoint(c) == file, "re-encoding differs from the file");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  std::string file("PNTRCKP1", 8);
  file.append(reinterpret_cast<const char *>(data), size);
  const uint32_t crc = pntr::checkpoint_crc(file.data(), file.size());
  file.append(reinterpret_cast<const char *>(&crc), 4);

  pntr::CheckpointData c;
  std::string err;
  const pntr::CheckpointExpect any;
  if (pntr::decode_checkpoint(file, "fuzz.ckpt", any, &c) == PNT_OK) {
    check_accepted(c, file);
    pntr::CheckpointExpect e;  // a render of the file's own size
    e.width = c.width;
    e.height = c.height;
    e.spp = size ? 1 + data[0] % 4 : 1;
    pntr::CheckpointData again;
    if (pntr::decode_checkpoint(file, "fuzz.ckpt", e, &again) == PNT_OK) {
      check_accepted(again, file);
    } else {
      err = pnt_last_error_message();
      FUZZ_CHECK(err.rfind("fuzz.ckpt: ", 0) == 0, "refused without a message: %s", err.c_str());
    }
  } else {
    err = pnt_last_error_message();
    FUZZ_CHECK(err.rfind("fuzz.ckpt: ", 0) == 0 && err.size() > 11,
               "refused without a message: %s", err.c_str());
  }
  return 0;
}
