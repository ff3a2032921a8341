# SPDX-License-Identifier: Apache-2.0
# PntInstall.cmake — `cmake --install` rules for pnt, included last by the
# top-level CMakeLists.txt (after lib/, adapters/, tests/).
#
# What an install holds (prefix-relative, GNUInstallDirs layout):
#   include/pnt/*.h                      the public C API
#   lib/libpnt.so.2 (-> .so.0.3.0), .so  shared, SONAME libpnt.so.<ABI>, only pnt_* exported
#   lib/libpnt.a                         static
#   lib/cmake/pnt/pnt{Config,ConfigVersion,Targets*}.cmake
#   lib/pkgconfig/pnt.pc
#
# Imported targets given by find_package(pnt CONFIG):
#   pnt::pnt_shared   libpnt.so
#   pnt::pnt_static   libpnt.a (drags -lm along)
#   pnt::pnt          pnt::pnt_shared, or pnt::pnt_static when the consumer
#                     sets PNT_USE_STATIC_LIBS ON before find_package (like
#                     FindBoost's Boost_USE_STATIC_LIBS). Shared is the
#                     default because that is what the ABI version and the
#                     version script exist for. (In-tree, pnt::pnt is the
#                     static library: tests need no rpath.)
#   pnt::<adapter>    any adapter target that joined the export set.
#
# Hook for adapters (later issues). In the adapter's CMakeLists.txt:
#   set_target_properties(pnt_vdb PROPERTIES EXPORT_NAME vdb)   # -> pnt::vdb
#   target_include_directories(pnt_vdb PUBLIC
#     $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
#     $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
#   install(TARGETS pnt_vdb EXPORT pntTargets
#           ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
#           LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
#   install(DIRECTORY include/pnt DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
#   # third-party packages the installed target needs (find_dependency args):
#   set_property(GLOBAL APPEND PROPERTY PNT_PACKAGE_DEPENDENCIES "OpenEXR CONFIG")
#   # a Find module the consumer needs on CMAKE_MODULE_PATH, if any:
#   set_property(GLOBAL APPEND PROPERTY PNT_PACKAGE_MODULE_PATHS
#                "/usr/lib/x86_64-linux-gnu/cmake/OpenVDB")
# A consumer then writes find_package(pnt CONFIG REQUIRED COMPONENTS vdb) and
# links pnt::vdb. A missing component makes find_package fail (REQUIRED) or
# sets pnt_vdb_FOUND FALSE. The export set is read at generate time, so the
# order of install(TARGETS ... EXPORT pntTargets) calls does not matter.
include_guard(GLOBAL)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(PNT_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/pnt" CACHE STRING
    "Where pntConfig.cmake goes, relative to the prefix")
set(PNT_INSTALL_PKGCONFIGDIR "${CMAKE_INSTALL_LIBDIR}/pkgconfig" CACHE STRING
    "Where pnt.pc goes, relative to the prefix")

# The ABI version the headers declare; the SONAME must carry the same number.
file(STRINGS "${PROJECT_SOURCE_DIR}/include/pnt/pnt_common.h" _pnt_abi_line
     REGEX "^#define PNT_ABI_VERSION [0-9]+")
string(REGEX REPLACE ".* ([0-9]+)$" "\\1" PNT_ABI_VERSION_FOR_PC "${_pnt_abi_line}")
get_target_property(_pnt_soversion pnt_shared SOVERSION)
if(NOT "${_pnt_soversion}" STREQUAL "${PNT_ABI_VERSION_FOR_PC}")
  message(WARNING "pnt: SOVERSION ${_pnt_soversion} of pnt_shared differs from "
                  "PNT_ABI_VERSION ${PNT_ABI_VERSION_FOR_PC} in pnt_common.h")
endif()

# Imported names pnt::pnt_static / pnt::pnt_shared (pnt::pnt is made by the
# config file, so that the consumer can choose).
set_target_properties(pnt_static PROPERTIES EXPORT_NAME pnt_static)
set_target_properties(pnt_shared PROPERTIES EXPORT_NAME pnt_shared)
# Windows consumers of the DLL need dllimport (PNT_API in pnt_common.h).
set_property(TARGET pnt_shared APPEND PROPERTY INTERFACE_COMPILE_DEFINITIONS
             $<$<PLATFORM_ID:Windows>:PNT_USING_SHARED>)

install(TARGETS pnt_static pnt_shared EXPORT pntTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT pnt_development
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT pnt_runtime
          NAMELINK_COMPONENT pnt_development
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT pnt_runtime
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY "${PROJECT_SOURCE_DIR}/include/pnt"
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT pnt_development
  FILES_MATCHING PATTERN "*.h")

install(EXPORT pntTargets NAMESPACE pnt:: FILE pntTargets.cmake
  DESTINATION ${PNT_INSTALL_CMAKEDIR} COMPONENT pnt_development)

# find_dependency() lines and module paths adapters asked for.
get_property(_pnt_deps GLOBAL PROPERTY PNT_PACKAGE_DEPENDENCIES)
get_property(_pnt_module_paths GLOBAL PROPERTY PNT_PACKAGE_MODULE_PATHS)
set(PNT_CONFIG_DEPENDENCIES "")
if(_pnt_module_paths)
  list(REMOVE_DUPLICATES _pnt_module_paths)
  foreach(p IN LISTS _pnt_module_paths)
    string(APPEND PNT_CONFIG_DEPENDENCIES
           "list(APPEND CMAKE_MODULE_PATH \"${p}\")\n")
  endforeach()
endif()
if(_pnt_deps)
  list(REMOVE_DUPLICATES _pnt_deps)
  foreach(d IN LISTS _pnt_deps)
    string(APPEND PNT_CONFIG_DEPENDENCIES "find_dependency(${d})\n")
  endforeach()
endif()

configure_package_config_file(
  "${CMAKE_CURRENT_LIST_DIR}/pntConfig.cmake.in"
  "${PROJECT_BINARY_DIR}/pntConfig.cmake"
  INSTALL_DESTINATION ${PNT_INSTALL_CMAKEDIR})
# 0.x: a minor release may change the API, so only the same minor matches.
if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(_pnt_compat SameMinorVersion)
else()
  set(_pnt_compat SameMajorVersion)
endif()
write_basic_package_version_file(
  "${PROJECT_BINARY_DIR}/pntConfigVersion.cmake"
  VERSION ${PROJECT_VERSION} COMPATIBILITY ${_pnt_compat})
install(FILES "${PROJECT_BINARY_DIR}/pntConfig.cmake"
              "${PROJECT_BINARY_DIR}/pntConfigVersion.cmake"
  DESTINATION ${PNT_INSTALL_CMAKEDIR} COMPONENT pnt_development)

# pnt.pc finds its prefix from its own location (${pcfiledir}), so the tree
# stays correct after `cmake --install --prefix X` or a DESTDIR copy.
# (An absolute pkgconfig/lib/include dir cannot be relocated: use it as is.)
if(IS_ABSOLUTE "${PNT_INSTALL_PKGCONFIGDIR}")
  set(PNT_PC_PREFIX "${CMAKE_INSTALL_PREFIX}")
else()
  file(RELATIVE_PATH _pnt_up "/prefix/${PNT_INSTALL_PKGCONFIGDIR}" "/prefix")
  string(REGEX REPLACE "/$" "" _pnt_up "${_pnt_up}")
  set(PNT_PC_PREFIX "\${pcfiledir}/${_pnt_up}")
endif()
foreach(d LIBDIR INCLUDEDIR)
  if(IS_ABSOLUTE "${CMAKE_INSTALL_${d}}")
    set(PNT_PC_${d} "${CMAKE_INSTALL_${d}}")
  else()
    set(PNT_PC_${d} "\${prefix}/${CMAKE_INSTALL_${d}}")
  endif()
endforeach()
configure_file("${CMAKE_CURRENT_LIST_DIR}/pnt.pc.in"
               "${PROJECT_BINARY_DIR}/pnt.pc" @ONLY)
install(FILES "${PROJECT_BINARY_DIR}/pnt.pc"
  DESTINATION ${PNT_INSTALL_PKGCONFIGDIR} COMPONENT pnt_development)
