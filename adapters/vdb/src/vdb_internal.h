/* SPDX-License-Identifier: Apache-2.0 */
// vdb_internal.h — the bridge between the NanoVDB side (vdb_volume.cpp) and
// the one OpenVDB translation unit (vdb_openvdb.cpp). Only NanoVDB types
// cross it, so the renderer never sees an OpenVDB header.
#ifndef PNT_VDB_INTERNAL_H
#define PNT_VDB_INTERNAL_H

#include <nanovdb/util/GridHandle.h>
#include <nanovdb/util/HostBuffer.h>

#include <string>

namespace pnt_vdb_detail {

// Reads the float grid `grid_name` ("" = first float grid) from a .vdb file
// and converts it to NanoVDB. Returns false with *err set on failure.
bool read_openvdb(const std::string &path, const std::string &grid_name,
                  nanovdb::GridHandle<nanovdb::HostBuffer> *out,
                  std::string *err);

}  // namespace pnt_vdb_detail

#endif
