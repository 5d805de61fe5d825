# The real-time catching pipeline (no files, no YAML, no MuJoCo): every build.
imacatch_add_library(catcher
  SOURCES method.cpp pre_catch.cpp pipeline.cpp level_out.cpp
  DEPS Eigen3::Eigen imacatch_control imacatch_planning imacatch_estimation)
