# SPDX-License-Identifier: Apache-2.0
# Unit tests of the pbrt-v4 adapter (adapters/pbrt); no pbrt-v4 needed.
if(NOT TARGET pnt_pbrt)
  return()
endif()

add_executable(pnt_pbrt_tests test_handles.cpp test_clamp.cpp
  test_iterators.cpp test_progressive.cpp test_convergence.cpp
  test_probes.cpp)
target_link_libraries(pnt_pbrt_tests PRIVATE pnt::pbrt GTest::gtest_main)
target_compile_options(pnt_pbrt_tests PRIVATE ${PNT_WARNINGS})
gtest_discover_tests(pnt_pbrt_tests DISCOVERY_MODE PRE_TEST
  PROPERTIES ENVIRONMENT "PNT_TEST_TMPDIR=${CMAKE_CURRENT_BINARY_DIR}")

# Several threads share one pool of recorders, and the learning phase's
# wave loop runs over threads: also run under TSan.
add_executable(pnt_pbrt_threaded_tests test_threaded.cpp test_learning.cpp)
target_link_libraries(pnt_pbrt_threaded_tests PRIVATE pnt::pbrt GTest::gtest_main)
target_compile_options(pnt_pbrt_threaded_tests PRIVATE ${PNT_WARNINGS})
gtest_discover_tests(pnt_pbrt_threaded_tests DISCOVERY_MODE PRE_TEST
  PROPERTIES LABELS threaded)

# pbrt_patch/README.md's patch size is the patch's (git apply --numstat).
find_program(PNT_GIT git)
if(PNT_GIT)
  add_test(NAME pbrt_patch_readme_size_matches_patch
    COMMAND sh ${PROJECT_SOURCE_DIR}/pbrt_patch/tools/patch_size.sh --check)
  set_tests_properties(pbrt_patch_readme_size_matches_patch PROPERTIES LABELS nosan)
endif()

# pbrt_patch/tools/verify.py and scenes/generate.sh without pbrt-v4 (fake
# builds); numpy not needed.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND AND TARGET pnt_pbrt_volume)
  foreach(_case
      missing_numpy_names_the_running_interpreter_and_the_fix
      stock_and_patched_take_a_build_folder_or_the_pbrt_executable
      generate_writes_only_under_its_output_folder
      verify_finds_generated_data_in_data_or_says_how_to_make_it)
    add_test(NAME pbrt_patch_tools.${_case}
      COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/test_pbrt_patch_tools.py
              ${PROJECT_SOURCE_DIR} $<TARGET_FILE:pnt_pbrt_volume>
              PbrtPatchTools.test_${_case})
    set_tests_properties(pbrt_patch_tools.${_case} PROPERTIES LABELS nosan)
  endforeach()
endif()
