# libotforce_drivers: the device drivers (stage, haptic) as their own shared library, with
# the conventions of libotforce (otforce/common.h) and its own version script.
pkg_check_modules(SERIALPORT REQUIRED IMPORTED_TARGET libserialport)
# comedilib.h (Debian libcomedi-dev) for the comedi: detector's types and signatures only:
# libcomedi itself is loaded at run time (src/detector/comedi.cpp), never linked.
pkg_check_modules(COMEDI REQUIRED comedilib)
# OpenCV (found at the top level) for the file: and opencv: cameras.
set(OTF_OPENCV_LIBRARIES ${OTF_OPENCV_CORE} ${OTF_OPENCV_IMGPROC} ${OTF_OPENCV_IMGCODECS} ${OTF_OPENCV_VIDEOIO})

# The simulated specimen and the operator's hand (model/sim): the physics the sim: devices
# run in time (src/sim), and that otf-sim's experiments step in process.
add_library(otf_sim_model STATIC model/sim/world.cpp model/sim/operator.cpp)
set_target_properties(otf_sim_model PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(otf_sim_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/model)
target_link_libraries(otf_sim_model PUBLIC otforce::otforce Eigen3::Eigen)

# Header-only: the termios speed of a baud rate, which otf-emu sets on its side of the
# pseudo-terminal too (tools/). A tool may include this and nothing else of the drivers'
# insides.
add_library(otf_termios_speed INTERFACE)
target_include_directories(otf_termios_speed INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/shared)

# Image files read page by page at their own depth: the file: camera's frames, and
# otf-vision's input (tools/), which may include this and nothing else of the drivers.
add_library(otf_image_stack STATIC shared/camera/image_stack.cpp)
set_target_properties(otf_image_stack PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(otf_image_stack PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/shared)
target_include_directories(otf_image_stack SYSTEM PUBLIC ${OTF_OPENCV_INCLUDE})
target_link_libraries(otf_image_stack PUBLIC ${OTF_OPENCV_CORE} ${OTF_OPENCV_IMGPROC} ${OTF_OPENCV_IMGCODECS})

# The drivers' objects once, for the shared library and for the fuzz targets that reach
# the internal protocol parsers (tests/CMakeLists.txt).
add_library(otforce_drivers_objects OBJECT
  src/uri/uri.cpp
  src/serial/ascii.cpp
  src/serial/serial_link.cpp
  src/serial/trace.cpp
  src/replay/replay.cpp
  src/stage/stage.cpp
  src/stage/sim_stage.cpp
  src/stage/jena_nv40.cpp
  src/stage/pi_gcs.cpp
  src/haptic/haptic.cpp
  src/haptic/sim_haptic.cpp
  src/haptic/openhaptics.cpp
  src/haptic/haply2diy.cpp
  src/camera/camera.cpp
  src/camera/file_camera.cpp
  src/camera/opencv_camera.cpp
  src/camera/sim_camera.cpp
  src/detector/detector.cpp
  src/detector/comedi.cpp
  src/detector/sim_detector.cpp
  src/detector/replay_detector.cpp
  src/detector/camera_detector.cpp
  src/sim/bounded_file.cpp
  src/sim/specimen.cpp
  src/sim/rig.cpp
  src/capi/device.cpp
  src/capi/sim.cpp
  src/capi/stage.cpp
  src/capi/haptic.cpp
  src/capi/camera.cpp
  src/capi/detector.cpp)
set_target_properties(otforce_drivers_objects PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  C_VISIBILITY_PRESET hidden
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
# src is PUBLIC for the tests and fuzz targets that link these objects to reach the
# internals; libotforce's own internals (otf_internal) stay PRIVATE.
target_include_directories(otforce_drivers_objects PUBLIC include src)
target_include_directories(otforce_drivers_objects SYSTEM PRIVATE ${OTF_OPENCV_INCLUDE} ${COMEDI_INCLUDE_DIRS})
target_compile_definitions(otforce_drivers_objects PRIVATE OTF_BUILDING)
find_package(Threads REQUIRED)
set(OTF_DRIVERS_DEPENDENCIES otf_sim_model otf_termios_speed otf_image_stack PkgConfig::SERIALPORT ${OTF_OPENCV_LIBRARIES}
    nlohmann_json::nlohmann_json Threads::Threads ${CMAKE_DL_LIBS})
target_link_libraries(otforce_drivers_objects PUBLIC otforce::otforce ${OTF_DRIVERS_DEPENDENCIES}
  PRIVATE otf_internal)

add_library(otforce_drivers SHARED $<TARGET_OBJECTS:otforce_drivers_objects>)
add_library(otforce::otforce_drivers ALIAS otforce_drivers)
target_include_directories(otforce_drivers PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# otforce is PUBLIC: the headers include otforce/common.h and otf_strerror names the codes.
target_link_libraries(otforce_drivers PUBLIC otforce::otforce
  PRIVATE otf_internal ${OTF_DRIVERS_DEPENDENCIES})

set(OTF_DRIVERS_VERSION_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/otforce_drivers.map)
target_link_options(otforce_drivers PRIVATE
  "LINKER:--version-script=${OTF_DRIVERS_VERSION_SCRIPT}")
# As for libotforce: a sanitized clang build leaves the sanitizer runtime to the executable.
if(NOT (OTF_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang"))
  target_link_options(otforce_drivers PRIVATE "LINKER:--no-undefined")
endif()
set_target_properties(otforce_drivers PROPERTIES
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}
  LINK_DEPENDS ${OTF_DRIVERS_VERSION_SCRIPT}
  # libotforce lies in the same directory once installed, in any prefix (and in the wheel).
  INSTALL_RPATH "$ORIGIN")

install(TARGETS otforce_drivers EXPORT otforceTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/otforce DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.h")
file(RELATIVE_PATH OTF_PC_TO_PREFIX "/p/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/p")
configure_file(cmake/otforce_drivers.pc.in ${CMAKE_CURRENT_BINARY_DIR}/otforce_drivers.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/otforce_drivers.pc
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
