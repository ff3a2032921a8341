// SPDX-License-Identifier: Apache-2.0
// exr_stub.cpp — used when OpenEXR is not found: EXR output is skipped.
#include "image_io.h"

namespace pntr {

bool have_exr() { return false; }

bool write_exr(const std::string &path, int, int, const std::vector<float> &,
               const std::vector<Channel> &, std::string *err) {
  *err = path + ": this build has no OpenEXR";
  return false;
}

bool read_exr(const std::string &path, int *, int *, std::vector<float> *,
              const std::vector<std::string> &, std::vector<std::vector<float>> *,
              std::string *err) {
  *err = path + ": this build has no OpenEXR";
  return false;
}

}  // namespace pntr
