if(NOT IMACATCH_WITH_MUJOCO)
  return()
endif()
imacatch_add_library(sim
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/testbed.cpp ${CMAKE_CURRENT_SOURCE_DIR}/sensor_filter.cpp ${CMAKE_CURRENT_SOURCE_DIR}/pose_capacity.cpp
  DEPS mujoco::mujoco Eigen3::Eigen imacatch_control imacatch_model_mujoco)
