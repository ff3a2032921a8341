# SPDX-License-Identifier: Apache-2.0
# Tracker and test-media tests: media formulas, the RNG, and the statistical
# properties of every estimator (unbiasedness, variance law, clamped media,
# progressive convergence, adaptive ratio tracking's cost x variance).
add_executable(pnt_trackers_unit_tests test_media.cpp test_rng.cpp test_tracker_api.cpp
  test_probes.cpp test_degenerate.cpp test_discover.cpp)
target_link_libraries(pnt_trackers_unit_tests PRIVATE pnt::media pnt::trackers GTest::gtest_main)
target_compile_options(pnt_trackers_unit_tests PRIVATE ${PNT_WARNINGS})
gtest_discover_tests(pnt_trackers_unit_tests DISCOVERY_MODE PRE_TEST)

# The statistical tests: heavy (millions of density evaluations), so not run
# in the sanitizer builds; pnt_tracker_tests covers the same code there.
add_executable(pnt_tracker_stat_tests test_unbiased.cpp test_progressive.cpp test_control.cpp)
target_link_libraries(pnt_tracker_stat_tests PRIVATE pnt::media pnt::trackers GTest::gtest_main)
target_compile_options(pnt_tracker_stat_tests PRIVATE ${PNT_WARNINGS})
gtest_discover_tests(pnt_tracker_stat_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS nosan)

# Right at every pass count on the hard media (defaults vs the paper's
# method); statistical, so not in the sanitizer builds.
add_executable(pnt_tracker_bias_tests test_bias.cpp)
target_link_libraries(pnt_tracker_bias_tests PRIVATE pnt::media pnt::trackers GTest::gtest_main)
target_compile_options(pnt_tracker_bias_tests PRIVATE ${PNT_WARNINGS})
gtest_discover_tests(pnt_tracker_bias_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS nosan)
