// SPDX-License-Identifier: Apache-2.0
// png_stub.cpp — used when libpng is not found: the PNG preview is skipped.
#include "image_io.h"
#include "pnt_fail.h"

namespace pntr {

bool have_png() { return false; }

pnt_status write_png(const std::string &path, int, int, const std::vector<float> &, float) {
  return pnt_fail(PNT_ERROR_UNSUPPORTED_VERSION, "%s: this build has no libpng", path.c_str());
}

}  // namespace pntr
