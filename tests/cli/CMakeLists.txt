if(NOT TARGET imacatch)
  return()
endif()
# issue 15: the CLI's failure cases end to end (exit codes, messages, no partial outputs).
imacatch_add_test(test_cli_robustness SOURCES test_cli_robustness.cpp DEPS nlohmann_json::nlohmann_json TIMEOUT 120)
target_compile_definitions(test_cli_robustness PRIVATE IMACATCH_CLI="$<TARGET_FILE:imacatch>")
add_dependencies(test_cli_robustness imacatch)
