// SPDX-License-Identifier: Apache-2.0
// exr_stub.cpp — used when OpenEXR is not found: EXR output is skipped.
#include "image_io.h"
#include "pnt_fail.h"

namespace pntr {

bool have_exr() { return false; }

pnt_status write_exr(const std::string &path, int, int, const std::vector<float> &,
                     const std::vector<Channel> &) {
  return pnt_fail(PNT_ERROR_UNSUPPORTED_VERSION, "%s: this build has no OpenEXR", path.c_str());
}

pnt_status read_exr(const std::string &path, int *, int *, std::vector<float> *,
                    const std::vector<std::string> &, std::vector<std::vector<float>> *) {
  return pnt_fail(PNT_ERROR_UNSUPPORTED_VERSION, "%s: this build has no OpenEXR", path.c_str());
}

}  // namespace pntr
