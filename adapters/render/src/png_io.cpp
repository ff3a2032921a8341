// png_io.cpp — the tone-mapped PNG preview: exposure, clamp to [0,1], sRGB
// encoding, 8 bits; libpng writes it.
#include "image_io.h"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <unistd.h>

namespace pntr {

bool have_png() { return true; }

static unsigned char srgb8(float v) {
  v = std::min(1.0f, std::max(0.0f, v));
  float s = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
  return (unsigned char)std::lround(s * 255.0f);
}

bool write_png(const std::string &path, int width, int height, const std::vector<float> &rgb,
               float exposure, std::string *err) {
  std::vector<unsigned char> px(size_t(width) * size_t(height) * 3);
  float k = std::exp2(exposure);
  for (size_t i = 0; i < px.size(); ++i) px[i] = srgb8(rgb[i] * k);
  std::string tmp = path + ".tmp" + std::to_string(getpid()) + ".png";
  FILE *f = std::fopen(tmp.c_str(), "wb");
  if (!f) { *err = "cannot write " + tmp; return false; }
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
    std::remove(tmp.c_str());
    *err = path + ": libpng failed";
    return false;
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), 8, PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < height; ++y) png_write_row(png, px.data() + size_t(y) * size_t(width) * 3);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fclose(f) != 0 || std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    *err = "cannot write " + path;
    return false;
  }
  return true;
}

}  // namespace pntr
