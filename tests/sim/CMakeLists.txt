imacatch_add_test(sim_testbed_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/testbed_test.cpp
  DEPS imacatch_sim imacatch_control
  ALLOC_COUNTER TIMEOUT 120)
