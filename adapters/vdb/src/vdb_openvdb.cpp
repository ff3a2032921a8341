// SPDX-License-Identifier: Apache-2.0
// vdb_openvdb.cpp — the only translation unit of the renderer that includes
// OpenVDB (its templates compile slowly). Reads a float grid from a .vdb file
// and converts it once to an in-memory NanoVDB grid, which the rest of the
// adapter samples.
#include "vdb_internal.h"

#include <openvdb/openvdb.h>
#include <nanovdb/util/OpenToNanoVDB.h>

#include <exception>
#include <mutex>

namespace pnt_vdb_detail {

bool read_openvdb(const std::string &path, const std::string &grid_name,
                  nanovdb::GridHandle<nanovdb::HostBuffer> *out,
                  std::string *err) {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
  try {
    openvdb::io::File file(path);
    file.open(false);  // no delayed loading: the file is read now
    openvdb::GridBase::Ptr base;
    if (!grid_name.empty()) {
      if (!file.hasGrid(grid_name)) {
        *err = path + ": no grid named \"" + grid_name + "\"";
        return false;
      }
      base = file.readGrid(grid_name);
    } else {
      openvdb::GridPtrVecPtr grids = file.getGrids();
      for (const openvdb::GridBase::Ptr &g : *grids)
        if (g->isType<openvdb::FloatGrid>()) { base = g; break; }
      if (!base) {
        *err = path + ": no float grid in the file";
        return false;
      }
    }
    file.close();
    openvdb::FloatGrid::Ptr grid = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
    if (!grid) {
      *err = path + ": grid \"" + base->getName() + "\" is not a float grid";
      return false;
    }
    if (grid->getGridClass() == openvdb::GRID_LEVEL_SET) {
      *err = path + ": grid \"" + base->getName() +
             "\" is a level set, not a fog volume (convert it with "
             "openvdb::tools::sdfToFogVolume)";
      return false;
    }
    *out = nanovdb::openToNanoVDB<nanovdb::HostBuffer>(*grid);
    return true;
  } catch (const std::exception &e) {
    *err = path + ": " + e.what();
    return false;
  }
}

}  // namespace pnt_vdb_detail

extern "C" int pnt_vdb_has_openvdb(void) { return 1; }
