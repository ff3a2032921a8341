// SPDX-License-Identifier: Apache-2.0
// vdb_openvdb_stub.cpp — used when OpenVDB is not found: .vdb files are
// refused with a clear message (.nvdb files still load).
#include "vdb_internal.h"

namespace pnt_vdb_detail {

bool read_openvdb(const std::string &path, const std::string &,
                  nanovdb::GridHandle<nanovdb::HostBuffer> *,
                  std::string *err) {
  *err = path + ": this build has no OpenVDB (configure with OpenVDB "
                "installed, or convert the file to .nvdb)";
  return false;
}

}  // namespace pnt_vdb_detail

extern "C" int pnt_vdb_has_openvdb(void) { return 0; }
