# SPDX-License-Identifier: Apache-2.0
# pnt-grid's tests, and the multi-process tests (label mpi): mpirun --oversubscribe -np K for K = 1..4.
# Registered only when pnt_mpi was built (MPI found); root containers need
# the OMPI_ALLOW_RUN_AS_ROOT pair, and shared memory alone carries the data
# (no network: btl self,vader without the single-copy mechanism).
# pnt-grid merge needs no MPI: its tests always run.
add_executable(pnt_grid_tool_tests test_pnt_grid_tool.cpp)
target_link_libraries(pnt_grid_tool_tests PRIVATE pnt::pnt GTest::gtest_main)
target_compile_definitions(pnt_grid_tool_tests PRIVATE PNT_GRID_EXE="$<TARGET_FILE:pnt-grid>")
add_dependencies(pnt_grid_tool_tests pnt-grid)
gtest_discover_tests(pnt_grid_tool_tests DISCOVERY_MODE PRE_TEST)

# pnt-render built without MPI refuses mpirun -np K > 1 (the stub, tested
# alone so that builds with MPI cover it too).
if(TARGET pnt-render)
  add_executable(pnt_render_mpi_stub_tests test_render_mpi_stub.cpp
                 ${PROJECT_SOURCE_DIR}/adapters/render/src/render_mpi_stub.cpp)
  target_include_directories(pnt_render_mpi_stub_tests PRIVATE ${PNT_RENDER_PRIVATE_INCLUDE_DIR}
                             ${PNT_INTERNAL_INCLUDE_DIR})
  target_link_libraries(pnt_render_mpi_stub_tests PRIVATE pnt::render GTest::gtest_main)
  gtest_discover_tests(pnt_render_mpi_stub_tests DISCOVERY_MODE PRE_TEST)
endif()

if(NOT TARGET pnt_mpi)
  message(STATUS "pnt tests: MPI not found, the mpi tests are not registered")
  return()
endif()
set(PNT_MPIEXEC_ENV
  OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
  OMPI_MCA_btl=self,vader OMPI_MCA_btl_vader_single_copy_mechanism=none
  OMPI_MCA_rmaps_base_oversubscribe=1)
set(PNT_MPIEXEC_ENV "${PNT_MPIEXEC_ENV}" PARENT_SCOPE)
set(PNT_MPIEXEC ${MPIEXEC_EXECUTABLE} --oversubscribe ${MPIEXEC_NUMPROC_FLAG})
set(PNT_MPIEXEC "${PNT_MPIEXEC}" CACHE INTERNAL "mpirun with its flags, before K")

add_executable(pnt_mpi_end_pass_test test_mpi_end_pass.c)
target_link_libraries(pnt_mpi_end_pass_test PRIVATE pnt::mpi m)
target_compile_options(pnt_mpi_end_pass_test PRIVATE ${PNT_WARNINGS})
foreach(k 1 2 3 4)
  add_test(NAME mpi_end_pass_np${k}
           COMMAND ${PNT_MPIEXEC} ${k} $<TARGET_FILE:pnt_mpi_end_pass_test>)
  set_tests_properties(mpi_end_pass_np${k} PROPERTIES LABELS "mpi;nosan" TIMEOUT 120
    ENVIRONMENT "${PNT_MPIEXEC_ENV}" PASS_REGULAR_EXPRESSION "mpi_end_pass: ${k} ranks ok")
endforeach()

# pnt-render under mpirun: the same image and grid for K = 1..4, resume with
# another K, a killed rank ends the job, a rank that cannot start stops all.
if(TARGET pnt-render)
  foreach(mode identical resume kill startfail control)
    add_test(NAME mpi_render_${mode}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_render_mpi.sh ${mode}
                     $<TARGET_FILE:pnt-render> ${CMAKE_CURRENT_BINARY_DIR}/render_${mode}
                     ${PNT_MPIEXEC})
    set_tests_properties(mpi_render_${mode} PROPERTIES LABELS "mpi;nosan" TIMEOUT 300
      ENVIRONMENT "${PNT_MPIEXEC_ENV}" PASS_REGULAR_EXPRESSION "render_mpi ${mode}: ok")
  endforeach()
endif()
