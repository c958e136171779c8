find_package(NLopt 2.7 REQUIRED CONFIG)
# FFTW for the power spectra (Debian's libfftw3-dev ships no CMake package).
find_path(FFTW3_INCLUDE_DIR fftw3.h REQUIRED)
find_library(FFTW3_LIB fftw3 REQUIRED)

configure_file(include/otforce/version.h.in
               ${CMAKE_CURRENT_BINARY_DIR}/include/otforce/version.h @ONLY)

# The C++ helpers libotforce and libotforce_drivers share inside (otf::Error, option
# structs, the entry-point guard; core/, capi/guard.hpp). The thread's message store is not
# among them: it lives in libotforce alone (error_store.cpp), so there is one.
add_library(otf_internal STATIC src/core/error.cpp)
set_target_properties(otf_internal PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(otf_internal PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_BINARY_DIR}/include src)
target_compile_definitions(otf_internal PRIVATE OTF_BUILDING)

# The vision pipeline's objects once, for the shared library and for the test that reaches
# the detector's internals (tests/unit/test_vision_screen.cpp).
add_library(otforce_vision_objects OBJECT
  src/vision/assignment.cpp
  src/vision/classify.cpp
  src/vision/detect.cpp
  src/vision/fit.cpp
  src/vision/frame.cpp
  src/vision/model.cpp
  src/vision/radial.cpp
  src/vision/render.cpp
  src/vision/track.cpp)
set_target_properties(otforce_vision_objects PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
# src is PUBLIC for that test; the rest of the library's internals stay PRIVATE.
target_include_directories(otforce_vision_objects PUBLIC include ${CMAKE_CURRENT_BINARY_DIR}/include src)
target_include_directories(otforce_vision_objects SYSTEM PUBLIC ${OTF_OPENCV_INCLUDE})
target_compile_definitions(otforce_vision_objects PRIVATE OTF_BUILDING)
target_link_libraries(otforce_vision_objects PUBLIC otf_internal Eigen3::Eigen ${OTF_OPENCV_IMGPROC} ${OTF_OPENCV_CORE})

add_library(otforce SHARED
  src/core/error_store.cpp
  src/frames/frames.cpp
  src/physics/hydrodynamics.cpp
  src/scene/obstacle.cpp
  src/scene/grid.cpp
  src/scene/scene.cpp
  src/guidance/guidance.cpp
  src/guidance/governor.cpp
  src/guidance/planner.cpp
  src/metrics/metrics.cpp
  src/teleop/teleop.cpp
  src/feedback/bead_filter.cpp
  src/feedback/escape_cue.cpp
  src/feedback/passivity.cpp
  src/feedback/trap_feedback.cpp
  src/session/event_queue.cpp
  src/session/scene_sync.cpp
  src/session/session.cpp
  src/session/stage_history.cpp
  src/capi/session.cpp
  src/capi/common.cpp
  src/capi/frames.cpp
  src/capi/physics.cpp
  src/capi/scene.cpp
  src/capi/guidance.cpp
  src/capi/metrics.cpp
  src/capi/teleop.cpp
  src/fit/minimize.cpp
  src/trap/trap_model.cpp
  src/calibration/distributions.cpp
  src/calibration/learning_curve.cpp
  src/calibration/escape.cpp
  src/calibration/heights.cpp
  src/calibration/psd.cpp
  src/calibration/psd_model.cpp
  src/fit/quality.cpp
  src/capi/trap.cpp
  src/capi/learning.cpp
  src/capi/calibration.cpp
  $<TARGET_OBJECTS:otforce_vision_objects>
  src/capi/vision.cpp)
add_library(otforce::otforce ALIAS otforce)
# The disc fit's inner loop (fit.cpp, model.cpp) is arithmetic: tracing its comparisons
# for the fuzzer made fuzz_vision run at 10 inputs/s (57 % of the time in
# __sanitizer_cov_trace_*cmp) and guides nothing that depends on the input's structure.
# Without it: 33 inputs/s. Edge coverage and the sanitizers stay on.
# The segmentation's pixel loops (detect.cpp: the screen, the 3 x 3 sums) are plain loops
# over a row. GCC's -O2 cost model vectorizes only loops that need no scalar remainder, so
# they ran one pixel at a time; with the dynamic model the screen takes a third of the time.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_property(SOURCE src/vision/detect.cpp APPEND PROPERTY COMPILE_OPTIONS "-fvect-cost-model=dynamic")
endif()
if(OTF_FUZZ)
  set_source_files_properties(src/vision/fit.cpp src/vision/model.cpp PROPERTIES
    COMPILE_OPTIONS "-fno-sanitize-coverage=trace-cmp")
endif()

target_include_directories(otforce
  PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE src)
target_compile_definitions(otforce PRIVATE OTF_BUILDING)
target_include_directories(otforce SYSTEM PRIVATE ${FFTW3_INCLUDE_DIR} ${OTF_OPENCV_INCLUDE})
target_link_libraries(otforce PRIVATE otf_internal Eigen3::Eigen NLopt::nlopt ${FFTW3_LIB} ${OTF_OPENCV_IMGPROC} ${OTF_OPENCV_CORE})

set(OTF_VERSION_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/otforce.map)
target_link_options(otforce PRIVATE "LINKER:--version-script=${OTF_VERSION_SCRIPT}")
# clang links its sanitizer runtimes into executables only, so a sanitized clang build of
# the library must leave those symbols undefined.
if(NOT (OTF_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang"))
  target_link_options(otforce PRIVATE "LINKER:--no-undefined")
endif()
set_target_properties(otforce PROPERTIES
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}  # 0 until the ABI is frozen
  C_VISIBILITY_PRESET hidden
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  LINK_DEPENDS ${OTF_VERSION_SCRIPT})

# --- install: library, headers, CMake package, pkg-config -------------------------------
include(CMakePackageConfigHelpers)
set(OTF_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/otforce)

install(TARGETS otforce EXPORT otforceTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/otforce DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.h")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/include/otforce/version.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/otforce)
install(EXPORT otforceTargets NAMESPACE otforce:: DESTINATION ${OTF_CMAKE_DIR})

configure_package_config_file(cmake/otforceConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/otforceConfig.cmake INSTALL_DESTINATION ${OTF_CMAKE_DIR})
# Before 1.0 a minor release may break the ABI, so only the same minor version matches.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/otforceConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/otforceConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/otforceConfigVersion.cmake
  DESTINATION ${OTF_CMAKE_DIR})

# The .pc file finds its prefix from its own location, so an installed tree can be moved.
file(RELATIVE_PATH OTF_PC_TO_PREFIX "/p/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/p")
configure_file(cmake/otforce.pc.in ${CMAKE_CURRENT_BINARY_DIR}/otforce.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/otforce.pc
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
