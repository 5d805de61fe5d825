add_library(imacatch_test_common INTERFACE)
target_include_directories(imacatch_test_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(imacatch_test_common INTERFACE IMACATCH_TEST_SOURCE_DIR="${IMACATCH_SOURCE_DIR}")

add_library(imacatch_alloc_counter OBJECT alloc_counter.cpp)
target_include_directories(imacatch_alloc_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# The counter itself: it must see Eigen's, the C allocator's and operator new's allocations.
imacatch_add_test(test_alloc_counter SOURCES test_alloc_counter.cpp DEPS Eigen3::Eigen ALLOC_COUNTER)

# The robot model of the control/pipeline tests (test_robot_model.hpp): MuJoCo's when built with it.
target_link_libraries(imacatch_test_common INTERFACE imacatch_model)
if(IMACATCH_WITH_MUJOCO)
  target_link_libraries(imacatch_test_common INTERFACE imacatch_model_mujoco)
  target_compile_definitions(imacatch_test_common INTERFACE IMACATCH_TEST_WITH_MUJOCO=1)
endif()
