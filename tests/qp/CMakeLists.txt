imacatch_add_test(test_qp_dense SOURCES test_dense_qp.cpp DEPS imacatch_qp)
# Hard classes of issue 21 (generators in qp_generators.hpp).
imacatch_add_test(test_qp_dense_hard SOURCES test_dense_qp_hard.cpp DEPS imacatch_qp)
# Certified verdicts (kkt_check.hpp): wrong-sign multipliers, duality gap, Farkas certificates.
# The interior-point recovery (interior_point.hpp) and its use by DenseQp.
imacatch_add_test(test_qp_interior_point SOURCES test_interior_point.cpp DEPS imacatch_qp)
# Its crossover: x onto the face in long double, multipliers by NNLS with the angle rule.
imacatch_add_test(test_qp_face_refinement SOURCES test_face_refinement.cpp DEPS imacatch_qp)
imacatch_add_test(test_qp_kkt_check SOURCES test_kkt_check.cpp DEPS imacatch_qp)
imacatch_add_test(test_qp_hqp SOURCES test_hqp.cpp DEPS imacatch_qp)
imacatch_add_test(test_qp_axis_planner SOURCES test_axis_planner_qp.cpp DEPS imacatch_qp)
# The closed-form path (no row, or only the terminal velocity row, active) against the dense one.
imacatch_add_test(test_qp_axis_closed_form SOURCES test_axis_closed_form.cpp DEPS imacatch_qp)
# The structured planner-axis solver against the dense one, also on whole planner runs.
imacatch_add_test(test_qp_axis_banded SOURCES test_axis_banded_qp.cpp DEPS imacatch_qp imacatch_planning
  TIMEOUT 120)
imacatch_add_test(test_qp_json SOURCES test_qp_json.cpp DEPS imacatch_qp nlohmann_json::nlohmann_json)
imacatch_add_test(test_qp_alloc SOURCES test_qp_alloc.cpp DEPS imacatch_qp ALLOC_COUNTER)

# The CLI contract: `imacatch qp solve FILE.json` (only when the CLI target exists in this build).
if(TARGET imacatch)
  imacatch_add_test(test_qp_cli SOURCES test_qp_cli.cpp DEPS nlohmann_json::nlohmann_json)
  target_include_directories(test_qp_cli PRIVATE ${IMACATCH_SOURCE_DIR}/tests/apps)
  target_compile_definitions(test_qp_cli PRIVATE IMACATCH_CLI="$<TARGET_FILE:imacatch>")
  add_dependencies(test_qp_cli imacatch)
  add_test(NAME qp_cli_solve
    COMMAND $<TARGET_FILE:imacatch> qp solve ${CMAKE_CURRENT_SOURCE_DIR}/data/small_qp.json --reps 3)
  set_tests_properties(qp_cli_solve PROPERTIES
    PASS_REGULAR_EXPRESSION "\"status\": \"optimal\"[^$]*0\\.5,[^$]*0\\.5")
  add_test(NAME qp_cli_bad_file
    COMMAND $<TARGET_FILE:imacatch> qp solve ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_row.json)
  set_tests_properties(qp_cli_bad_file PROPERTIES WILL_FAIL TRUE)
  add_test(NAME qp_cli_bad_file_message
    COMMAND $<TARGET_FILE:imacatch> qp solve ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_row.json)
  set_tests_properties(qp_cli_bad_file_message PROPERTIES
    PASS_REGULAR_EXPRESSION "A: row 0 has 3 entries, expected 2")
endif()
