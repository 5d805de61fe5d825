# The imacatch CLI. Each sub-command lives in its own cmd_<name>.cpp and registers itself
# through command_registry.hpp, so blocks add commands without touching main.cpp.
file(GLOB IMACATCH_CMD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
file(GLOB IMACATCH_APP_SUPPORT CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support_*.cpp)
add_executable(imacatch main.cpp ${IMACATCH_CMD_SOURCES} ${IMACATCH_APP_SUPPORT})
set(IMACATCH_APP_LIBS)
foreach(block IN LISTS IMACATCH_BLOCKS)
  if(TARGET imacatch_${block})
    list(APPEND IMACATCH_APP_LIBS imacatch_${block})
  endif()
endforeach()
target_link_libraries(imacatch PRIVATE ${IMACATCH_APP_LIBS} CLI11::CLI11 nlohmann_json::nlohmann_json
  yaml-cpp Threads::Threads imacatch_warnings)
target_include_directories(imacatch PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(imacatch PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
