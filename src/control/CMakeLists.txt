imacatch_add_library(control
  SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/mujoco_robot_model.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/joint_impedance.cpp
  DEPS mujoco::mujoco Eigen3::Eigen)
