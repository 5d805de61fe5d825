imacatch_add_library(sim
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/testbed.cpp
  DEPS mujoco::mujoco Eigen3::Eigen imacatch_control)
