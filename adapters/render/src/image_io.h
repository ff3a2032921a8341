/* SPDX-License-Identifier: Apache-2.0 */
// image_io.h — pnt-render's image files: OpenEXR (float RGB + named AOV
// channels) and a tone-mapped 8-bit sRGB PNG preview. Both are encoded in
// memory and written by write_file_atomic (the core's pnt_file_write_atomic).
#ifndef PNT_RENDER_IMAGE_IO_H
#define PNT_RENDER_IMAGE_IO_H

#include <pnt/pnt_common.h>

#include <string>
#include <utility>
#include <vector>

namespace pntr {

struct Channel {
  std::string name;          // e.g. "aov.evaluations"
  const std::vector<float> *data;  // width*height values
};

// 1 if this build writes EXR (OpenEXR found), else 0; likewise PNG.
bool have_exr();
bool have_png();

// Errors: a pnt_status, the message in pnt_last_error_message().
pnt_status write_exr(const std::string &path, int width, int height, const std::vector<float> &rgb,
                     const std::vector<Channel> &aovs);
// Reads channels R, G, B (interleaved into rgb) and the named extra
// channels of an EXR file.
pnt_status read_exr(const std::string &path, int *width, int *height, std::vector<float> *rgb,
                    const std::vector<std::string> &extra,
                    std::vector<std::vector<float>> *extra_out);
// exposure in stops; values are clamped to [0,1] then sRGB-encoded.
pnt_status write_png(const std::string &path, int width, int height, const std::vector<float> &rgb,
                     float exposure);

pnt_status write_file_atomic(const std::string &path, const std::string &data);

}  // namespace pntr

#endif
