imacatch_add_library(qp
  SOURCES dense_qp.cpp hqp.cpp
  DEPS Eigen3::Eigen)
