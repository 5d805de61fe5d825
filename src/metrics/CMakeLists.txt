imacatch_add_library(metrics SOURCES trial_log.cpp metrics.cpp summary.cpp metrics_json.cpp DEPS Eigen3::Eigen nlohmann_json::nlohmann_json)
