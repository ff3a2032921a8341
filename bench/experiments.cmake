# pnt-experiments: the paper's central comparison (relMSE vs evaluations,
# majorant discovery, bias of the progressive average) on the test media.
# Run it with scripts/experiments.sh (tables + PNG plots in out/experiments).
if(TARGET pnt_trackers AND TARGET pnt_media)
  add_executable(pnt-experiments ${CMAKE_CURRENT_LIST_DIR}/experiments/experiments.c)
  target_link_libraries(pnt-experiments PRIVATE pnt_trackers pnt_media m)
  target_compile_options(pnt-experiments PRIVATE ${PNT_WARNINGS})
endif()
