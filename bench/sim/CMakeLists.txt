if(NOT IMACATCH_WITH_MUJOCO)
  return()
endif()
imacatch_add_bench(bench_sim
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/testbed_bench.cpp
  DEPS imacatch_sim imacatch_control)
