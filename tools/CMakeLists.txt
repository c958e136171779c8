# Command-line tools. They use libotforce only through its public C API, like any lab's code.
add_library(otf_cli STATIC cli/cli.cpp cli/progress.cpp)
target_include_directories(otf_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(otf_cli PUBLIC otforce::otforce)

add_executable(otf-calibrate otf-calibrate/main.cpp)
target_link_libraries(otf-calibrate PRIVATE otf_cli)

install(TARGETS otf-calibrate RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# otf-emu: the device emulator the driver tests and the throughput benchmark run against.
add_executable(otf-emu otf-emu/main.cpp otf-emu/jena_nv40.cpp otf-emu/pi_gcs.cpp
  otf-emu/haply2diy.cpp)
target_link_libraries(otf-emu PRIVATE otf_cli)
# Header-only: the termios speed table of the drivers.
target_include_directories(otf-emu PRIVATE ${PROJECT_SOURCE_DIR}/drivers/src)
install(TARGETS otf-emu RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The device tools: the shared command-line shape, then otf-stage and otf-haptic.
add_library(otf_device_cli STATIC cli/device_cli.cpp)
target_link_libraries(otf_device_cli PUBLIC otf_cli otforce::otforce_drivers)
add_executable(otf-stage otf-stage/main.cpp)
target_link_libraries(otf-stage PRIVATE otf_device_cli)
add_executable(otf-haptic otf-haptic/main.cpp)
target_link_libraries(otf-haptic PRIVATE otf_device_cli)
install(TARGETS otf-stage otf-haptic RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
