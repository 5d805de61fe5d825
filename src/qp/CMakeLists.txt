imacatch_add_library(qp
  SOURCES dense_qp.cpp face_refinement.cpp interior_point.cpp kkt_check.cpp hqp.cpp axis_banded_qp.cpp axis_closed_form.cpp axis_planner_qp.cpp osqp_form.cpp qp_json.cpp
  DEPS Eigen3::Eigen)
# JSON stays an implementation detail: the qp headers expose only Eigen and std.
target_link_libraries(imacatch_qp PRIVATE nlohmann_json::nlohmann_json)
