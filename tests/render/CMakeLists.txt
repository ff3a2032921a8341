# SPDX-License-Identifier: Apache-2.0
# pnt-render tests: parser, image-level renderer checks (analytic pnt_media
# media), thread-count independence (threaded), VDB sources and the CLI.
if(NOT TARGET pnt_render_core)
  message(STATUS "pnt render tests: pnt-render not built -> skipped")
  return()
endif()

add_executable(pnt_render_tests test_parser.cpp test_render.cpp test_render_simd.cpp
  test_render_discovery.cpp test_render_control.cpp test_render_reference.cpp)
target_include_directories(pnt_render_tests PRIVATE ${PNT_RENDER_PRIVATE_INCLUDE_DIR})
target_link_libraries(pnt_render_tests PRIVATE pnt::render GTest::gtest_main)
target_compile_definitions(pnt_render_tests PRIVATE
  PNT_RENDER_TEST_SCENES="${CMAKE_CURRENT_SOURCE_DIR}/scenes"
  PNT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(pnt_render_tests DISCOVERY_MODE PRE_TEST
  PROPERTIES ENVIRONMENT "PNT_TEST_TMPDIR=${CMAKE_CURRENT_BINARY_DIR}")

# Bad input of every kind (issue 12): parser, renderer set-up and the CLI.
add_executable(pnt_render_bad_input_tests test_bad_input.cpp test_render_hardening.cpp)
target_include_directories(pnt_render_bad_input_tests PRIVATE ${PNT_RENDER_PRIVATE_INCLUDE_DIR})
target_link_libraries(pnt_render_bad_input_tests PRIVATE pnt::render GTest::gtest_main)
target_compile_definitions(pnt_render_bad_input_tests PRIVATE
  PNT_RENDER_BIN="$<TARGET_FILE:pnt-render>")
add_dependencies(pnt_render_bad_input_tests pnt-render)
gtest_discover_tests(pnt_render_bad_input_tests DISCOVERY_MODE PRE_TEST
  PROPERTIES ENVIRONMENT "PNT_TEST_TMPDIR=${CMAKE_CURRENT_BINARY_DIR}")

add_executable(pnt_render_convergence_tests test_render_convergence.cpp)
target_include_directories(pnt_render_convergence_tests PRIVATE ${PNT_RENDER_PRIVATE_INCLUDE_DIR})
target_link_libraries(pnt_render_convergence_tests PRIVATE pnt::render GTest::gtest_main)
gtest_discover_tests(pnt_render_convergence_tests DISCOVERY_MODE PRE_TEST
  PROPERTIES LABELS nosan)

add_executable(pnt_render_bias_tests test_render_bias.cpp)
target_include_directories(pnt_render_bias_tests PRIVATE ${PNT_RENDER_PRIVATE_INCLUDE_DIR})
target_link_libraries(pnt_render_bias_tests PRIVATE pnt::render GTest::gtest_main)
gtest_discover_tests(pnt_render_bias_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS nosan)

# A measuring tool, not a test (issue 17): bias vs grid resolution.
add_executable(pnt_bias_scan bias_scan.cpp)
target_include_directories(pnt_bias_scan PRIVATE ${PNT_RENDER_PRIVATE_INCLUDE_DIR})
target_link_libraries(pnt_bias_scan PRIVATE pnt::render GTest::gtest)

add_executable(pnt_render_threaded_tests test_render_threads.cpp)
target_include_directories(pnt_render_threaded_tests PRIVATE ${PNT_RENDER_PRIVATE_INCLUDE_DIR})
target_link_libraries(pnt_render_threaded_tests PRIVATE pnt::render GTest::gtest_main)
gtest_discover_tests(pnt_render_threaded_tests DISCOVERY_MODE PRE_TEST
  PROPERTIES LABELS threaded)

# Test volumes are generated at test time (never committed).
if(TARGET pnt-make-volumes)
  set(_vols ${CMAKE_CURRENT_BINARY_DIR}/volumes)
  add_test(NAME render.make_volumes COMMAND pnt-make-volumes ${_vols})
  set_tests_properties(render.make_volumes PROPERTIES FIXTURES_SETUP render_volumes)

  add_executable(pnt_render_vdb_cli_tests test_vdb_cli.cpp)
  target_include_directories(pnt_render_vdb_cli_tests PRIVATE ${PNT_RENDER_PRIVATE_INCLUDE_DIR})
target_link_libraries(pnt_render_vdb_cli_tests PRIVATE pnt::render GTest::gtest_main)
  target_compile_definitions(pnt_render_vdb_cli_tests PRIVATE
    PNT_TEST_VOLUMES="${_vols}" PNT_RENDER_BIN="$<TARGET_FILE:pnt-render>")
  add_dependencies(pnt_render_vdb_cli_tests pnt-render)
  gtest_discover_tests(pnt_render_vdb_cli_tests DISCOVERY_MODE PRE_TEST
    PROPERTIES ENVIRONMENT "PNT_TEST_TMPDIR=${CMAKE_CURRENT_BINARY_DIR}"
               FIXTURES_REQUIRED render_volumes)
else()
  message(STATUS "pnt render tests: no pnt-make-volumes (OpenVDB) -> VDB and CLI tests skipped")
endif()
