# SPDX-License-Identifier: Apache-2.0
# Packaging and ABI tests (issue 6).
#   packaging_install_consumers: cmake --install into a scratch prefix, then
#     external consumers via find_package(pnt CONFIG) and via pkg-config.
#   abi_check: exported symbols + public struct layouts of libpnt.so match
#     the record abi/pnt-abi-<PNT_ABI_VERSION>.txt.
# Both are labelled nosan: a sanitizer build's libpnt.so needs the sanitizer
# runtime in every consumer, and the layout does not depend on sanitizers.

find_program(PNT_PKG_CONFIG pkg-config)
find_program(PNT_NM nm)
find_program(PNT_READELF readelf)
find_package(Python3 COMPONENTS Interpreter)

if(PNT_PKG_CONFIG AND PNT_READELF AND PNT_NM)
  add_test(NAME packaging_install_consumers
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_packaging_test.sh
            ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/install-test
            ${CMAKE_COMMAND} ${CMAKE_C_COMPILER} ${CMAKE_GENERATOR} $<CONFIG>)
  set_tests_properties(packaging_install_consumers PROPERTIES
    LABELS "nosan;packaging" TIMEOUT 300)
else()
  message(STATUS "pnt: packaging test skipped (needs pkg-config, nm, readelf)")
endif()

# pnt added with add_subdirectory (as pbrt-v4's patch does) configures only
# the core and pnt::pbrt; PNT_PBRT_ONLY OFF in the parent brings the rest.
# Configure-only projects in the build tree (a few seconds each).
# (Each starts from an empty folder: a cached PNT_PBRT_ONLY would hide the default.)
foreach(_case "pbrt-only;" "all;-DPNT_PBRT_ONLY=OFF -DEXPECT_ALL=ON")
  list(GET _case 0 _dir)
  list(GET _case 1 _args)
  set(_bin ${CMAKE_CURRENT_BINARY_DIR}/subproject-${_dir})
  set(_cmd_${_dir} sh -c "rm -rf '${_bin}' && '${CMAKE_COMMAND}' -S '${CMAKE_CURRENT_SOURCE_DIR}/subproject' -B '${_bin}' -G '${CMAKE_GENERATOR}' -DPNT_SOURCE_DIR='${PROJECT_SOURCE_DIR}' ${_args}")
endforeach()
add_test(NAME packaging_subproject_configures_only_core_and_pbrt COMMAND ${_cmd_pbrt-only})
add_test(NAME packaging_subproject_pbrt_only_off_configures_every_adapter COMMAND ${_cmd_all})
set_tests_properties(packaging_subproject_configures_only_core_and_pbrt
  packaging_subproject_pbrt_only_off_configures_every_adapter PROPERTIES
  LABELS "nosan;packaging" TIMEOUT 120)

# Prints every public struct's size, alignment and field offsets, and the
# values of the public enums, from the installed-style headers.
add_executable(pnt_abi_layout abi/abi_layout.c)
target_link_libraries(pnt_abi_layout PRIVATE pnt::pnt)
target_compile_options(pnt_abi_layout PRIVATE ${PNT_WARNINGS})

if(Python3_FOUND AND PNT_NM AND PNT_READELF)
  set(_abi_args
    --library $<TARGET_FILE:pnt_shared>
    --layout-tool $<TARGET_FILE:pnt_abi_layout>
    --headers ${PROJECT_SOURCE_DIR}/include/pnt
    --records ${CMAKE_CURRENT_SOURCE_DIR}/abi
    --nm ${PNT_NM} --readelf ${PNT_READELF})
  add_test(NAME abi_check COMMAND Python3::Interpreter
           ${CMAKE_CURRENT_SOURCE_DIR}/abi/abi_check.py ${_abi_args})
  set_tests_properties(abi_check PROPERTIES LABELS "nosan;packaging" TIMEOUT 60)
  # After a deliberate change: cmake --build <build> --target pnt_abi_record
  # rewrites abi/pnt-abi-<PNT_ABI_VERSION>.txt (review the diff, commit it).
  add_custom_target(pnt_abi_record
    COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/abi/abi_check.py
            ${_abi_args} --write
    DEPENDS pnt_shared pnt_abi_layout VERBATIM)
else()
  message(STATUS "pnt: ABI check skipped (needs python3, nm, readelf)")
endif()
