imacatch_add_library(control
  SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/joint_impedance.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/orientation.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/clik_task.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/dim_task.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/joint_limits.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/stiffness_policy.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/hqp_controller.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/impact_detector.cpp
  DEPS Eigen3::Eigen imacatch_qp)
