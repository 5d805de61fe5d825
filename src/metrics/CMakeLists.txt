imacatch_add_library(metrics SOURCES trial_log.cpp metrics.cpp summary.cpp DEPS Eigen3::Eigen)
