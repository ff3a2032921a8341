/* SPDX-License-Identifier: Apache-2.0 */
// checkpoint_io.h — pnt-render's checkpoint file as bytes: the encoder and
// the checking decoder, apart from the renderer (standard library, zlib's
// crc32 and the pnt core only), so the checkpoint fuzz target compiles them
// alone.
//
// Layout (version 6, little-endian as the host writes it): magic
// "PNTRCKP1", u32 version, u32 fingerprint length + bytes, u32 width,
// height, the counters, u8 discovered, u64 schedule-state size + the
// schedule's pnt_schedule_save bytes (its own versioned, checksummed
// format), u64 indicator count + doubles, the per-pixel film buffers, u64 grid size +
// pnt_grid_serialize bytes, u64 learning-state size + the grid's
// pnt_grid_save_learning_state bytes (0 for the paper's rule), u32 crc32 of
// everything before it. The learning state's content is checked by the
// core when the renderer loads it (pnt_grid_load_learning_state).
//
// decode_checkpoint refuses a checksum mismatch AND, since a matching
// checksum proves nothing about a crafted file, checks every field: sizes
// consistent with width x height and the file length (before allocating),
// counts consistent with each other (exceeded <= evaluations, image passes
// <= passes, ...), every float finite and in its range, flags 0 or 1, the
// schedule's state valid (pnt_schedule_load) and consistent with the
// counters, the grid valid (pnt_grid_deserialize). A version-5 file (the
// schedule as raw fields) is refused with a message saying so: the old
// layout had no warm-up-settled flag of the schedule's own. False with "name: reason" in *err; *out is then
// unspecified (the caller adopts nothing).
#ifndef PNT_RENDER_CHECKPOINT_IO_H
#define PNT_RENDER_CHECKPOINT_IO_H

#include <pnt/pnt_schedule.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace pntr {

constexpr uint32_t kCheckpointVersion = 6;  // 4: complete fingerprint, checked fields;
                                            // 5: the grid's learning state;
                                            // 6: pnt_schedule_save's bytes

struct CheckpointData {
  std::string fingerprint;
  uint32_t width = 0, height = 0;
  uint64_t passes = 0, total_evals = 0, total_exceeded = 0, total_probes = 0;
  double weight_sum = 0;
  uint64_t image_passes = 0, discovery_evals = 0;
  bool discovered = false;
  std::string schedule;                     // pnt_schedule_save bytes
  std::vector<double> indicator;
  std::vector<double> sum;                  // 3 per pixel
  std::vector<uint64_t> evals, exceeded;    // per pixel
  std::vector<uint32_t> last_evals, last_exceeded;
  std::vector<float> last;                  // 3 per pixel
  std::vector<float> last_initial;          // per pixel, in [0, 1]
  std::string grid;                         // pnt_grid_serialize bytes
  std::string learning;                     // pnt_grid_save_learning_state bytes
};

// What the reading render expects; 0 = anything (the fuzz target).
struct CheckpointExpect {
  uint32_t width = 0, height = 0;
  uint64_t grid_cells = 0;
  int spp = 0;
};

// The file's bytes (crc32 appended).
std::string encode_checkpoint(const CheckpointData &c);
// Checks and decodes `data` (see above). CORRUPT_DATA with "name: why" in
// pnt_last_error_message() when it is not a checkpoint this run can use.
pnt_status decode_checkpoint(const std::string &data, const std::string &name,
                             const CheckpointExpect &expect, CheckpointData *out);
// crc32 of n bytes (zlib), what the file's last 4 bytes hold.
uint32_t checkpoint_crc(const char *p, size_t n);

}  // namespace pntr

#endif
