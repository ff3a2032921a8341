# SPDX-License-Identifier: Apache-2.0
# The house check's function limits and allowlist logic (scripts/house_limits.py).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND)
  add_test(NAME house_limits COMMAND Python3::Interpreter
           ${CMAKE_CURRENT_SOURCE_DIR}/test_house_limits.py ${PROJECT_SOURCE_DIR})
  set_tests_properties(house_limits PROPERTIES LABELS nosan TIMEOUT 60)
endif()
