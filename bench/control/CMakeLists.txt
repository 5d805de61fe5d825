if(NOT TARGET imacatch_sim)
  return()
endif()
imacatch_add_bench(bench_control
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/controller_bench.cpp
  DEPS imacatch_sim imacatch_control)
