// SPDX-License-Identifier: Apache-2.0
// render_mpi_stub.cpp — pnt-render built without MPI: always one process;
// a launch by mpirun with K > 1 is refused (K copies would each render the
// whole image and overwrite each other's files).
#include "render_dist.h"
#include "pnt_fail.h"

#include <cstdlib>

namespace pntr {

Cluster::~Cluster() = default;

pnt_status Cluster::start(int *, char ***) {
  for (const char *var : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"}) {
    const char *v = std::getenv(var);
    if (v && std::atoi(v) > 1)
      return pnt_fail(PNT_ERROR_UNSUPPORTED_VERSION,
                      "started by mpirun with %s processes, but this pnt-render was built "
                      "without MPI (install libopenmpi-dev and rebuild)", v);
  }
  return PNT_OK;
}

unsigned Cluster::agree(unsigned flags) { return flags; }

bool Cluster::same(const std::string &) { return true; }

}  // namespace pntr
