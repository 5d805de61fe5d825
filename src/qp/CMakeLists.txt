imacatch_add_library(qp
  SOURCES dense_qp.cpp hqp.cpp axis_planner_qp.cpp
  DEPS Eigen3::Eigen)
