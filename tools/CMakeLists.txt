# Command-line tools. They use libotforce only through its public C API, like any lab's code.
# OpenCV draws the --plot PNGs, in a module (otf-plot.so) that the tools load only when
# they plot: a tool that does not plot starts without OpenCV's codecs (issue 13).

# Every tool finds libotforce and libotforce_drivers relative to itself once installed.
set(CMAKE_INSTALL_RPATH "${OTF_TOOL_RPATH}")
# Installs tools into bin/ and records them for their man pages (docs/CMakeLists.txt) and
# the installed-tree test (tests/install/relocated.sh).
function(otf_install_tools)
  install(TARGETS ${ARGN} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  set_property(GLOBAL APPEND PROPERTY OTF_INSTALLED_TOOLS ${ARGN})
endfunction()

# Helper modules and programs: beside the executables in the build tree; installed in
# lib/otforce, found relative to the executable (cli/modules.hpp).
file(RELATIVE_PATH OTF_MODULE_DIR_FROM_BIN ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_LIBDIR}/otforce)
set(OTF_MODULE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/otforce)
# What is installed there finds libotforce one folder up.
set(OTF_MODULE_RPATH "$ORIGIN/..")

add_library(otf-plot MODULE cli/plot.cpp)
set_target_properties(otf-plot PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
                      INSTALL_RPATH "${OTF_MODULE_RPATH}")
target_include_directories(otf-plot PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(otf-plot SYSTEM PRIVATE ${OTF_OPENCV_INCLUDE})
target_link_libraries(otf-plot PRIVATE ${OTF_OPENCV_IMGCODECS} ${OTF_OPENCV_IMGPROC} ${OTF_OPENCV_CORE})
install(TARGETS otf-plot LIBRARY DESTINATION ${OTF_MODULE_INSTALL_DIR})

add_library(otf_cli STATIC cli/cli.cpp cli/progress.cpp cli/plot_loader.cpp cli/modules.cpp)
target_include_directories(otf_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(otf_cli PRIVATE OTF_MODULE_DIR_FROM_BIN="${OTF_MODULE_DIR_FROM_BIN}")
target_link_libraries(otf_cli PUBLIC otforce::otforce nlohmann_json::nlohmann_json PRIVATE ${CMAKE_DL_LIBS})
add_dependencies(otf_cli otf-plot)

# The data readers of otf-calibrate and otf-learn: delimited text here; HDF5 (and MATLAB
# v7.3), MATLAB v5 (matio) and NumPy .npy/.npz (libzip) in a module, otf-readers.so,
# loaded only when a binary file is read (HDF5 alone loads some 35 libraries).
set_target_properties(otf_cli PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(otf_readers STATIC cli/table.cpp cli/text_table.cpp)
set_target_properties(otf_readers PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(otf_readers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(otf_readers PUBLIC otf_cli PRIVATE ${CMAKE_DL_LIBS} Threads::Threads)
find_package(HDF5 REQUIRED COMPONENTS C)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
add_library(otf-readers MODULE cli/binary_table.cpp)
set_target_properties(otf-readers PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
                      INSTALL_RPATH "${OTF_MODULE_RPATH}")
target_include_directories(otf-readers SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(otf-readers PRIVATE otf_readers ${HDF5_C_LIBRARIES} PkgConfig::MATIO PkgConfig::LIBZIP)
install(TARGETS otf-readers LIBRARY DESTINATION ${OTF_MODULE_INSTALL_DIR})

# otf-calibrate: the fits, light enough to start in milliseconds; its rig commands (run)
# are a helper program, otf-calibrate-rig, which alone loads the drivers and their camera
# stack. otf-calibrate runs it in its own place (exec) for those commands.
add_library(otf_calibrate_fits STATIC otf-calibrate/fits.cpp otf-calibrate/psd.cpp)
target_link_libraries(otf_calibrate_fits PUBLIC otf_readers)
add_executable(otf-calibrate otf-calibrate/main.cpp)
target_link_libraries(otf-calibrate PRIVATE otf_calibrate_fits)
add_executable(otf-calibrate-rig otf-calibrate/main.cpp otf-calibrate/run.cpp)
target_compile_definitions(otf-calibrate-rig PRIVATE OTF_CALIBRATE_RIG)
target_link_libraries(otf-calibrate-rig PRIVATE otf_calibrate_fits otf_device_cli otf_sim otforce::otforce_drivers)
add_dependencies(otf-calibrate otf-calibrate-rig otf-readers)
set_target_properties(otf-calibrate-rig PROPERTIES INSTALL_RPATH "${OTF_MODULE_RPATH}")
install(TARGETS otf-calibrate-rig RUNTIME DESTINATION ${OTF_MODULE_INSTALL_DIR})

add_executable(otf-bench-guidance otf-bench-guidance/main.cpp)
target_link_libraries(otf-bench-guidance PRIVATE otf_cli)
add_executable(otf-learn otf-learn/main.cpp)
target_link_libraries(otf-learn PRIVATE otf_readers)
add_dependencies(otf-learn otf-readers)

otf_install_tools(otf-calibrate otf-learn)

# The paper's experiments in simulation, on the drivers' model of the specimen and the
# operator (drivers/model/sim).
add_library(otf_sim STATIC sim/experiments.cpp)
target_include_directories(otf_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(otf_sim PUBLIC otf_sim_model otforce::otforce Eigen3::Eigen)

add_executable(otf-sim otf-sim/main.cpp)
target_link_libraries(otf-sim PRIVATE otf_cli otf_sim nlohmann_json::nlohmann_json)
otf_install_tools(otf-sim)

# otf-emu: the device emulator the driver tests and the throughput benchmark run against.
add_executable(otf-emu otf-emu/main.cpp otf-emu/jena_nv40.cpp otf-emu/pi_gcs.cpp
  otf-emu/haply2diy.cpp)
# The drivers' termios speed table (header-only), the one piece of them it shares.
target_link_libraries(otf-emu PRIVATE otf_cli otf_termios_speed)
otf_install_tools(otf-emu)

# The device tools: the shared command-line shape, then otf-stage, otf-haptic and
# otf-detector.
add_library(otf_device_cli STATIC cli/device_cli.cpp)
target_link_libraries(otf_device_cli PUBLIC otf_cli otforce::otforce_drivers)
# What otf-stage and otf-haptic share beyond that: the serial port list (libserialport's
# enumeration) and their reports (nlohmann-json).
pkg_check_modules(TOOLS_SERIALPORT REQUIRED IMPORTED_TARGET libserialport)
add_library(otf_device_tools STATIC device_tools/ports.cpp device_tools/report.cpp)
target_include_directories(otf_device_tools PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(otf_device_tools PUBLIC otf_cli nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::TOOLS_SERIALPORT)
add_executable(otf-stage otf-stage/main.cpp)
target_link_libraries(otf-stage PRIVATE otf_device_cli otf_device_tools)
add_executable(otf-haptic otf-haptic/main.cpp)
target_link_libraries(otf-haptic PRIVATE otf_device_cli otf_device_tools)
add_executable(otf-detector otf-detector/main.cpp)
target_link_libraries(otf-detector PRIVATE otf_device_cli otf_device_tools)
otf_install_tools(otf-stage otf-haptic otf-detector)

# The drivers' throughput benchmark: JSON with the byte-time limit as its same-run baseline.
add_executable(otf-bench-drivers otf-bench-drivers/main.cpp)
target_link_libraries(otf-bench-drivers PRIVATE otforce::otforce_drivers otf_cli nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
add_dependencies(otf-bench-drivers otf-emu)

# otf-vision reads and writes images with OpenCV's imgcodecs (and videos with videoio),
# JSON with nlohmann-json; the library's vision API does the rest. Its scene-file reader is
# a library of its own, so that the fuzz target can link it.
add_library(otf_vision_scene STATIC otf-vision/scene_file.cpp)
target_include_directories(otf_vision_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(otf_vision_scene PUBLIC otforce::otforce PRIVATE nlohmann_json::nlohmann_json)
add_executable(otf-vision otf-vision/main.cpp)
target_include_directories(otf-vision SYSTEM PRIVATE ${OTF_OPENCV_INCLUDE})
target_link_libraries(otf-vision PRIVATE otf_cli otf_vision_scene otf_image_stack nlohmann_json::nlohmann_json
  ${OTF_OPENCV_VIDEOIO} ${OTF_OPENCV_IMGCODECS} ${OTF_OPENCV_IMGPROC} ${OTF_OPENCV_CORE})

otf_install_tools(otf-vision)

# otf-teleop, the main job: the loops over the devices, vision, and the bird's-eye view.
find_package(Threads REQUIRED)
# The task reader is a library of its own, so that the fuzz target can link it.
add_library(otf_teleop_task STATIC otf-teleop/task.cpp)
target_include_directories(otf_teleop_task PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(otf_teleop_task PUBLIC otf_cli Eigen3::Eigen PRIVATE nlohmann_json::nlohmann_json)
add_executable(otf-teleop otf-teleop/main.cpp otf-teleop/view.cpp otf-teleop/rig.cpp
  otf-teleop/trial_log.cpp otf-teleop/report.cpp otf-teleop/haptic_loop.cpp)
target_include_directories(otf-teleop PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(otf-teleop SYSTEM PRIVATE ${OTF_OPENCV_INCLUDE})
target_link_libraries(otf-teleop PRIVATE otf_cli otf_device_cli otf_teleop_task otforce::otforce_drivers nlohmann_json::nlohmann_json Threads::Threads
  ${OTF_OPENCV_HIGHGUI} ${OTF_OPENCV_VIDEOIO} ${OTF_OPENCV_IMGCODECS} ${OTF_OPENCV_IMGPROC} ${OTF_OPENCV_CORE})
otf_install_tools(otf-teleop)
