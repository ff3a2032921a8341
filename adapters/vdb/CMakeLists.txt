# SPDX-License-Identifier: Apache-2.0
# adapters/vdb: density sources from OpenVDB (.vdb) and NanoVDB (.nvdb) files,
# and the test-volume generator pnt-make-volumes.
#   PNT_WITH_NANOVDB  (ON when nanovdb/NanoVDB.h is found) builds pnt_vdb.
#   PNT_WITH_OPENVDB  (ON when OpenVDB is found) adds .vdb reading and the
#                     generator. OpenVDB is used in vdb_openvdb.cpp and the
#                     generator only: its templates compile slowly.
find_path(PNT_NANOVDB_INCLUDE_DIR nanovdb/NanoVDB.h)
if(PNT_NANOVDB_INCLUDE_DIR)
  set(_pnt_nanovdb_default ON)
else()
  set(_pnt_nanovdb_default OFF)
endif()
option(PNT_WITH_NANOVDB "Build the NanoVDB/OpenVDB density sources" ${_pnt_nanovdb_default})
if(NOT PNT_WITH_NANOVDB)
  message(STATUS "pnt vdb: NanoVDB headers not found -> skipping .nvdb/.vdb media and pnt-make-volumes")
  return()
endif()

list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB QUIET)
find_package(TBB QUIET)
find_library(PNT_IMATH_LIBRARY NAMES Imath-3_1 Imath)
if(OpenVDB_FOUND AND TARGET OpenVDB::openvdb AND PNT_IMATH_LIBRARY)
  set(_pnt_openvdb_default ON)
else()
  set(_pnt_openvdb_default OFF)
endif()
option(PNT_WITH_OPENVDB "Read .vdb files with OpenVDB and build pnt-make-volumes" ${_pnt_openvdb_default})

add_library(pnt_vdb STATIC src/vdb_volume.cpp src/nvdb_reader.cpp)
target_include_directories(pnt_vdb PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                   PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${PNT_NANOVDB_INCLUDE_DIR}
                                           ${PNT_INTERNAL_INCLUDE_DIR})
set_target_properties(pnt_vdb PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(pnt_vdb PUBLIC pnt::pnt)
add_library(pnt::vdb ALIAS pnt_vdb)

if(PNT_WITH_OPENVDB)
  message(STATUS "pnt vdb: OpenVDB found -> .vdb input and pnt-make-volumes enabled")
  target_sources(pnt_vdb PRIVATE src/vdb_openvdb.cpp)
  target_link_libraries(pnt_vdb PRIVATE OpenVDB::openvdb ${PNT_IMATH_LIBRARY})
  if(TARGET TBB::tbb)
    target_link_libraries(pnt_vdb PRIVATE TBB::tbb)
  endif()

  add_executable(pnt-make-volumes tools/make_volumes.cpp)
  target_link_libraries(pnt-make-volumes PRIVATE OpenVDB::openvdb ${PNT_IMATH_LIBRARY})
  if(TARGET TBB::tbb)
    target_link_libraries(pnt-make-volumes PRIVATE TBB::tbb)
  endif()
else()
  message(STATUS "pnt vdb: OpenVDB not found -> .vdb input and pnt-make-volumes SKIPPED (.nvdb still read)")
  target_sources(pnt_vdb PRIVATE src/vdb_openvdb_stub.cpp)
endif()
set(PNT_HAVE_OPENVDB ${PNT_WITH_OPENVDB} PARENT_SCOPE)
