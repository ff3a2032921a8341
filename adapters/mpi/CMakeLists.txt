# SPDX-License-Identifier: Apache-2.0
# adapters/mpi:
#   pnt-grid (always; plain C, no MPI): `pnt-grid merge a b -o all` for
#     farms of independent jobs (tools/pnt_grid.c);
#   pnt_mpi (pnt::mpi, when MPI is found and PNT_WITH_MPI is ON, optional
#     like OpenCL): the pass boundary across MPI ranks (include/pnt/pnt_mpi.h).
add_executable(pnt-grid tools/pnt_grid.c)
target_link_libraries(pnt-grid PRIVATE pnt::pnt)
target_compile_options(pnt-grid PRIVATE ${PNT_WARNINGS})

find_package(MPI COMPONENTS C QUIET)
option(PNT_WITH_MPI "Build pnt_mpi and pnt-render for mpirun (needs MPI)" ${MPI_C_FOUND})
if(NOT MPI_C_FOUND OR NOT PNT_WITH_MPI)
  message(STATUS "pnt: MPI not found or PNT_WITH_MPI=OFF, skipping pnt_mpi (and pnt-render under mpirun)")
  return()
endif()
message(STATUS "pnt: MPI found (${MPI_C_LIBRARIES}) -> pnt_mpi")
add_library(pnt_mpi STATIC src/pnt_mpi.c)
target_include_directories(pnt_mpi PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${PNT_INTERNAL_INCLUDE_DIR})
target_link_libraries(pnt_mpi PUBLIC pnt::pnt MPI::MPI_C)
# C++ users (pnt-render) take the C API only, not MPI's old C++ bindings.
target_compile_definitions(pnt_mpi PUBLIC OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
target_compile_options(pnt_mpi PRIVATE ${PNT_WARNINGS})
set_target_properties(pnt_mpi PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(pnt::mpi ALIAS pnt_mpi)
