if(NOT IMACATCH_WITH_MUJOCO)
  return()
endif()
imacatch_add_bench(bench_render SOURCES bench_render.cpp DEPS imacatch_render)
