imacatch_add_test(control_robot_model_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/robot_model_test.cpp
  DEPS imacatch_control
  ALLOC_COUNTER TIMEOUT 60)
if(TARGET imacatch_sim)
  imacatch_add_test(control_hqp_controller_test
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/hqp_controller_test.cpp
    DEPS imacatch_sim imacatch_control
    ALLOC_COUNTER TIMEOUT 120)
endif()
imacatch_add_test(control_hqp_tasks_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/hqp_tasks_test.cpp
  DEPS imacatch_control
  TIMEOUT 60)
imacatch_add_test(control_impact_detector_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/impact_detector_test.cpp
  DEPS imacatch_control
  ALLOC_COUNTER TIMEOUT 60)
