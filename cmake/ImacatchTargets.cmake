# Helpers so that every block declares its library, tests and benchmarks the same way.

# imacatch_add_library(<block> SOURCES a.cpp b.cpp DEPS lib... )
# Creates target imacatch_<block> (static), public include dir include/.
function(imacatch_add_library block)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(imacatch_${block} STATIC ${ARG_SOURCES})
  target_include_directories(imacatch_${block} PUBLIC ${IMACATCH_SOURCE_DIR}/include)
  target_link_libraries(imacatch_${block} PUBLIC ${ARG_DEPS} PRIVATE imacatch_warnings)
  target_compile_definitions(imacatch_${block} PUBLIC
    IMACATCH_MODEL_DIR="${IMACATCH_MODEL_DIR}"
    IMACATCH_CONFIG_DIR="${IMACATCH_CONFIG_DIR}"
    IMACATCH_SHARED_DIR="${IMACATCH_SHARED_DIR}")
  add_library(imacatch::${block} ALIAS imacatch_${block})
endfunction()

# imacatch_add_test(<name> SOURCES t.cpp DEPS lib... [ALLOC_COUNTER] [TIMEOUT s])
# ALLOC_COUNTER links the global operator new/delete counter (tests/common/alloc_counter.hpp).
function(imacatch_add_test name)
  cmake_parse_arguments(ARG "ALLOC_COUNTER" "TIMEOUT" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} imacatch_test_common GTest::gtest GTest::gtest_main imacatch_warnings)
  if(ARG_ALLOC_COUNTER)
    target_link_libraries(${name} PRIVATE imacatch_alloc_counter)
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  gtest_discover_tests(${name} WORKING_DIRECTORY ${IMACATCH_SOURCE_DIR}
    PROPERTIES TIMEOUT ${ARG_TIMEOUT} DISCOVERY_TIMEOUT 60)
endfunction()

# imacatch_add_bench(<name> SOURCES b.cpp DEPS lib...)
function(imacatch_add_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} benchmark::benchmark benchmark::benchmark_main imacatch_warnings)
endfunction()
