imacatch_add_library(planning
  SOURCES planner_config.cpp kinematic_bound.cpp velocity_matching_planner.cpp
          fixed_position_planner.cpp reference_interpolator.cpp catch_height_selector.cpp poc_planner.cpp
  DEPS imacatch_qp imacatch_estimation Eigen3::Eigen)
