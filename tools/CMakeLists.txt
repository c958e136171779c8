# Command-line tools. They use libotforce only through its public C API, like any lab's code.
add_library(otf_cli STATIC cli/cli.cpp cli/progress.cpp)
target_include_directories(otf_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(otf_cli PUBLIC otforce::otforce)

add_executable(otf-calibrate otf-calibrate/main.cpp)
target_link_libraries(otf-calibrate PRIVATE otf_cli)

install(TARGETS otf-calibrate RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

add_executable(otf-bench-guidance otf-bench-guidance/main.cpp)
target_link_libraries(otf-bench-guidance PRIVATE otf_cli)
