# The model block: the analytic Panda on the control tests' independent truths (robot_model_test.cpp
# compiled once more on the analytic model), its rigid-arm plant, and (with MuJoCo) the adapter
# against the analytic model to 1e-9.
imacatch_add_test(model_analytic_robot_model_test
  SOURCES ${IMACATCH_SOURCE_DIR}/tests/control/robot_model_test.cpp
  DEPS imacatch_control imacatch_model
  ALLOC_COUNTER TIMEOUT 60)
target_compile_definitions(model_analytic_robot_model_test PRIVATE IMACATCH_TEST_FORCE_ANALYTIC=1)
target_include_directories(model_analytic_robot_model_test PRIVATE ${IMACATCH_SOURCE_DIR}/tests/control)
imacatch_add_test(model_rigid_arm_plant_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_rigid_arm_plant.cpp
  DEPS imacatch_model
  ALLOC_COUNTER TIMEOUT 60)
target_include_directories(model_rigid_arm_plant_test PRIVATE ${IMACATCH_SOURCE_DIR}/tests/control)
if(IMACATCH_WITH_MUJOCO)
  imacatch_add_test(model_mujoco_adapter_test
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_mujoco_adapter.cpp
    DEPS imacatch_model_mujoco imacatch_control
    TIMEOUT 60)
  target_include_directories(model_mujoco_adapter_test PRIVATE ${IMACATCH_SOURCE_DIR}/tests/control)
endif()
