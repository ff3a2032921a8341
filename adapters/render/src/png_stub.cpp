// SPDX-License-Identifier: Apache-2.0
// png_stub.cpp — used when libpng is not found: the PNG preview is skipped.
#include "image_io.h"

namespace pntr {

bool have_png() { return false; }

bool write_png(const std::string &path, int, int, const std::vector<float> &, float,
               std::string *err) {
  *err = path + ": this build has no libpng";
  return false;
}

}  // namespace pntr
