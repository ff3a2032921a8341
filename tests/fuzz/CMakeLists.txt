# SPDX-License-Identifier: Apache-2.0
# Fuzz targets of pnt (issue 6). Two ways in:
#
# 1. Inside the pnt build (tests/CMakeLists.txt adds this folder): every
#    target is built with replay_main.c instead of libFuzzer and a CTest test
#    fuzz_replay_<target> runs it over corpus/<target> and regressions/<target>
#    (works with any compiler, and under the ASan/UBSan and TSan builds).
#
# 2. Standalone, with clang (scripts/fuzz-short.sh, scripts/fuzz-long.sh):
#      cmake -S tests/fuzz -B build/fuzz -DCMAKE_C_COMPILER=clang
#    builds the core from lib/*.c with coverage instrumentation and one
#    libFuzzer binary fuzz_<target> per target (-fsanitize=fuzzer,address,
#    undefined), plus the replay binaries and make_seeds.
#
# Targets: grid_api (the C API driven by bytes), deserialize (the majorant
# file loader), schedule_state (the schedule's saved-state loader), pbrt_parser (pnt-render's scene parser, when it exists),
# checkpoint (pnt-render's checkpoint reader), cli (its option parser),
# nanovdb (adapters/vdb's .nvdb reader, when the NanoVDB headers exist). A new
# target is one pnt_add_fuzz_target() call, a corpus/<name>/ folder of small
# seeds, a regressions/<name>/ folder, and optionally <name>.dict.
cmake_minimum_required(VERSION 3.20)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  project(pnt_fuzz LANGUAGES C CXX)
  set(CMAKE_C_STANDARD 11)
  set(CMAKE_C_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(PNT_FUZZ_STANDALONE ON)
  enable_testing()
else()
  set(PNT_FUZZ_STANDALONE OFF)
endif()

get_filename_component(PNT_FUZZ_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
set(PNT_FUZZ_DIR "${CMAKE_CURRENT_SOURCE_DIR}")

if(PNT_FUZZ_STANDALONE)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang" OR NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "the libFuzzer build needs clang "
                        "(-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++)")
  endif()
  set(PNT_FUZZ_SANITIZERS "address,undefined" CACHE STRING "sanitizers besides fuzzer")
  # E.g. -fno-sanitize=float-cast-overflow to keep fuzzing past a known,
  # reported bug (after the sanitizer flags, so it wins).
  set(PNT_FUZZ_EXTRA_FLAGS "" CACHE STRING "extra compile flags for the fuzz build")
  separate_arguments(_extra UNIX_COMMAND "${PNT_FUZZ_EXTRA_FLAGS}")
  set(_san -fsanitize=${PNT_FUZZ_SANITIZERS} -fno-sanitize-recover=all
           -fno-omit-frame-pointer -g -O1 ${_extra})
  file(GLOB _core_sources CONFIGURE_DEPENDS "${PNT_FUZZ_ROOT}/lib/*.c")
  # Coverage-instrumented core for the fuzzers...
  add_library(pnt_fuzz_core STATIC ${_core_sources})
  target_include_directories(pnt_fuzz_core PUBLIC "${PNT_FUZZ_ROOT}/include")
  target_compile_options(pnt_fuzz_core PRIVATE ${_san} -fsanitize=fuzzer-no-link)
  target_link_libraries(pnt_fuzz_core PUBLIC m)
  # ...and a plain one for make_seeds and the replays.
  add_library(pnt_replay_core STATIC ${_core_sources})
  target_include_directories(pnt_replay_core PUBLIC "${PNT_FUZZ_ROOT}/include")
  target_compile_options(pnt_replay_core PRIVATE ${_san})
  target_link_options(pnt_replay_core PUBLIC -fsanitize=${PNT_FUZZ_SANITIZERS})
  target_link_libraries(pnt_replay_core PUBLIC m)
  set(_replay_core pnt_replay_core)
  set(_warn -Wall -Wextra -Wshadow -Wconversion -Wno-sign-conversion)
else()
  set(_replay_core pnt::pnt)
  set(_warn ${PNT_WARNINGS})
endif()

# pnt_add_fuzz_target(<name> SOURCES <files> [LIBS <targets>]
#                     [INCLUDES <dirs>] [FOREIGN])
# FOREIGN: the sources include other owners' code, built without our -W flags.
function(pnt_add_fuzz_target name)
  cmake_parse_arguments(F "FOREIGN" "" "SOURCES;LIBS;INCLUDES" ${ARGN})
  set(warn ${_warn})
  if(F_FOREIGN)
    set(warn "")
  endif()
  add_executable(fuzz_replay_${name} ${F_SOURCES} ${PNT_FUZZ_DIR}/replay_main.c)
  target_link_libraries(fuzz_replay_${name} PRIVATE ${_replay_core} ${F_LIBS})
  # lib/internal: pnt_fail.h, which adapter sources include.
  target_include_directories(fuzz_replay_${name} PRIVATE ${F_INCLUDES} "${PNT_FUZZ_ROOT}/lib/internal")
  target_compile_options(fuzz_replay_${name} PRIVATE ${warn})
  if(PNT_FUZZ_STANDALONE)
    target_compile_options(fuzz_replay_${name} PRIVATE ${_san})
  endif()
  add_test(NAME fuzz_replay_${name}
           COMMAND fuzz_replay_${name} ${PNT_FUZZ_DIR}/corpus/${name}
                   ${PNT_FUZZ_DIR}/regressions/${name})
  set_tests_properties(fuzz_replay_${name} PROPERTIES LABELS fuzz TIMEOUT 120)
  if(PNT_FUZZ_STANDALONE)
    add_executable(fuzz_${name} ${F_SOURCES})
    target_link_libraries(fuzz_${name} PRIVATE pnt_fuzz_core ${F_LIBS})
    target_include_directories(fuzz_${name} PRIVATE ${F_INCLUDES} "${PNT_FUZZ_ROOT}/lib/internal")
    target_compile_options(fuzz_${name} PRIVATE ${_san} -fsanitize=fuzzer ${warn})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,${PNT_FUZZ_SANITIZERS})
    set_property(GLOBAL APPEND PROPERTY PNT_FUZZERS fuzz_${name})
  endif()
endfunction()

pnt_add_fuzz_target(grid_api SOURCES ${PNT_FUZZ_DIR}/fuzz_grid_api.c)
pnt_add_fuzz_target(deserialize SOURCES ${PNT_FUZZ_DIR}/fuzz_deserialize.c)
pnt_add_fuzz_target(schedule_state SOURCES ${PNT_FUZZ_DIR}/fuzz_schedule_state.c)
# pnt-render's pbrt-v4 subset scene parser: three C++ files (standard
# library and POSIX only), compiled in directly so that neither OpenVDB nor
# the renderer's other dependencies are needed here.
set(_render_src "${PNT_FUZZ_ROOT}/adapters/render/src")
set(_pbrt_parser "${_render_src}/scene_parser.cpp")
if(EXISTS "${_pbrt_parser}")
  pnt_add_fuzz_target(pbrt_parser FOREIGN
    SOURCES ${PNT_FUZZ_DIR}/fuzz_pbrt_parser.cc "${_pbrt_parser}"
            "${_render_src}/scene_params.cpp" "${_render_src}/text_file.cpp"
    INCLUDES "${PNT_FUZZ_ROOT}/adapters/render/src" "${PNT_FUZZ_ROOT}/adapters/render/include")
endif()

# pnt-render's checkpoint reader (checkpoint_io.cpp: standard library, zlib
# and the pnt core only) and its command-line parser (options.cpp: the
# option table; it only includes the renderer's headers).
set(_checkpoint_io "${_render_src}/checkpoint_io.cpp")
find_package(ZLIB QUIET)
if(EXISTS "${_checkpoint_io}" AND ZLIB_FOUND)
  pnt_add_fuzz_target(checkpoint FOREIGN
    SOURCES ${PNT_FUZZ_DIR}/fuzz_checkpoint.cc "${_checkpoint_io}"
    LIBS ZLIB::ZLIB
    INCLUDES "${_render_src}" "${PNT_FUZZ_ROOT}/adapters/render/include")
endif()

set(_options "${_render_src}/options.cpp")
if(EXISTS "${_options}")
  pnt_add_fuzz_target(cli FOREIGN
    SOURCES ${PNT_FUZZ_DIR}/fuzz_cli.cc "${_options}"
    INCLUDES "${_render_src}" "${PNT_FUZZ_ROOT}/adapters/render/include"
             "${PNT_FUZZ_ROOT}/adapters/cpp/include" "${PNT_FUZZ_ROOT}/adapters/trackers/include"
             "${PNT_FUZZ_ROOT}/adapters/media/include" "${PNT_FUZZ_ROOT}/adapters/kernel/include")
endif()

# The .nvdb reader of adapters/vdb and the loader around it (NanoVDB is
# header-only; no OpenVDB: the stub answers for .vdb). Needs the NanoVDB
# headers, as the vdb adapter does.
if(NOT PNT_FUZZ_STANDALONE AND NOT TARGET pnt_vdb)
  set(_nanovdb_dir "")
else()
  find_path(PNT_NANOVDB_INCLUDE_DIR nanovdb/NanoVDB.h)
  set(_nanovdb_dir "${PNT_NANOVDB_INCLUDE_DIR}")
endif()
if(_nanovdb_dir)
  find_package(Threads REQUIRED)  # NanoVDB's forEach (the checksum) uses std::thread
  set(_vdb_src "${PNT_FUZZ_ROOT}/adapters/vdb/src")
  pnt_add_fuzz_target(nanovdb FOREIGN
    SOURCES ${PNT_FUZZ_DIR}/fuzz_nanovdb.cc "${_vdb_src}/nvdb_reader.cpp" "${_vdb_src}/vdb_volume.cpp"
            "${_vdb_src}/vdb_openvdb_stub.cpp"
    LIBS Threads::Threads
    INCLUDES "${_vdb_src}" "${PNT_FUZZ_ROOT}/adapters/vdb/include" "${_nanovdb_dir}")
  if(PNT_FUZZ_STANDALONE)
    target_compile_options(fuzz_nanovdb PRIVATE
      -fsanitize-coverage-ignorelist=${PNT_FUZZ_DIR}/nanovdb.coverage-ignore)
  endif()
endif()

add_executable(pnt_fuzz_make_seeds ${PNT_FUZZ_DIR}/make_seeds.c)
target_link_libraries(pnt_fuzz_make_seeds PRIVATE ${_replay_core})
target_compile_options(pnt_fuzz_make_seeds PRIVATE ${_warn})

if(PNT_FUZZ_STANDALONE)
  # What scripts/fuzz-short.sh builds: the libFuzzer binaries and make_seeds.
  get_property(_fuzzers GLOBAL PROPERTY PNT_FUZZERS)
  add_custom_target(pnt_fuzzers DEPENDS ${_fuzzers} pnt_fuzz_make_seeds)
endif()
