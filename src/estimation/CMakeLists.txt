imacatch_add_library(estimation
  SOURCES kalman_config.cpp catch_prediction.cpp
  DEPS Eigen3::Eigen)
