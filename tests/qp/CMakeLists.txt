imacatch_add_test(test_qp_dense SOURCES test_dense_qp.cpp DEPS imacatch_qp)
imacatch_add_test(test_qp_hqp SOURCES test_hqp.cpp DEPS imacatch_qp)
imacatch_add_test(test_qp_axis_planner SOURCES test_axis_planner_qp.cpp DEPS imacatch_qp)
