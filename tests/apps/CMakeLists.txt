imacatch_add_test(test_cli SOURCES test_cli.cpp DEPS nlohmann_json::nlohmann_json TIMEOUT 300)
target_compile_definitions(test_cli PRIVATE IMACATCH_CLI="$<TARGET_FILE:imacatch>")
add_dependencies(test_cli imacatch)
