# The robot-model block: the analytic Panda (no MuJoCo; the MuJoCo-free build's model and the
# tests' double), its rigid-arm plant, and the MuJoCo adapter (only with IMACATCH_WITH_MUJOCO).
imacatch_add_library(model
  SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/panda_parameters.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/reflected_mass_gradient.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/analytic_panda_model.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/rigid_arm_plant.cpp
  DEPS Eigen3::Eigen)
if(IMACATCH_WITH_MUJOCO)
  imacatch_add_library(model_mujoco
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/mujoco_robot_model.cpp
    DEPS mujoco::mujoco imacatch_model)
endif()
