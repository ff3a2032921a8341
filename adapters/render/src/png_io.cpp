// SPDX-License-Identifier: Apache-2.0
// png_io.cpp — the tone-mapped PNG preview: exposure, clamp to [0,1], sRGB
// encoding, 8 bits; libpng writes it.
#include "image_io.h"
#include "pnt_fail.h"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <string>

namespace pntr {

bool have_png() { return true; }

static unsigned char srgb8(float v) {
  v = std::min(1.0f, std::max(0.0f, v));
  float s = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
  return (unsigned char)std::lround(s * 255.0f);
}

static void append_bytes(png_structp png, png_bytep data, png_size_t size) {
  static_cast<std::string *>(png_get_io_ptr(png))->append(reinterpret_cast<char *>(data), size);
}

pnt_status write_png(const std::string &path, int width, int height, const std::vector<float> &rgb,
                     float exposure) {
  std::vector<unsigned char> px(size_t(width) * size_t(height) * 3);
  float k = std::exp2(exposure);
  for (size_t i = 0; i < px.size(); ++i) px[i] = srgb8(rgb[i] * k);
  // Encoded in memory, then written by the one atomic writer.
  std::string encoded;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return pnt_fail(PNT_ERROR_IO, "%s: libpng failed", path.c_str());
  }
  png_set_write_fn(png, &encoded, append_bytes, nullptr);
  png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), 8, PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < height; ++y) png_write_row(png, px.data() + size_t(y) * size_t(width) * 3);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return write_file_atomic(path, encoded);
}

}  // namespace pntr
