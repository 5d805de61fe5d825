if(NOT IMACATCH_WITH_MUJOCO)
  return()
endif()
imacatch_add_test(sim_testbed_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/testbed_test.cpp
  DEPS imacatch_sim imacatch_control
  ALLOC_COUNTER TIMEOUT 120)

# Offline tool (not a test): re-derives TestbedConfig::q0.
add_executable(sim_find_q0 ${CMAKE_CURRENT_SOURCE_DIR}/find_q0.cpp)
target_link_libraries(sim_find_q0 PRIVATE imacatch_sim imacatch_control imacatch_test_common imacatch_warnings)

imacatch_add_test(sim_lab_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/lab_test.cpp
  DEPS imacatch_sim imacatch_control
  TIMEOUT 120)

imacatch_add_test(sim_lab_margins_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/lab_margins_test.cpp
  DEPS imacatch_experiment imacatch_sim imacatch_control
  TIMEOUT 120)
