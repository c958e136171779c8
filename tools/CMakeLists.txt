# Command-line tools. They use libotforce only through its public C API, like any lab's code.
# OpenCV draws the --plot PNGs. Debian's -dev packages for single modules ship no CMake
# package, so find the headers and the three libraries directly.
find_path(OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_library(OPENCV_CORE_LIB opencv_core REQUIRED)
find_library(OPENCV_IMGPROC_LIB opencv_imgproc REQUIRED)
find_library(OPENCV_IMGCODECS_LIB opencv_imgcodecs REQUIRED)

add_library(otf_cli STATIC cli/cli.cpp cli/progress.cpp cli/csv.cpp cli/plot.cpp)
target_include_directories(otf_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(otf_cli SYSTEM PRIVATE ${OPENCV_INCLUDE_DIR})
target_link_libraries(otf_cli PUBLIC otforce::otforce
  PRIVATE ${OPENCV_IMGCODECS_LIB} ${OPENCV_IMGPROC_LIB} ${OPENCV_CORE_LIB})

add_executable(otf-calibrate otf-calibrate/main.cpp otf-calibrate/fits.cpp)
target_link_libraries(otf-calibrate PRIVATE otf_cli)

add_executable(otf-bench-guidance otf-bench-guidance/main.cpp)
target_link_libraries(otf-bench-guidance PRIVATE otf_cli)
add_executable(otf-learn otf-learn/main.cpp)
target_link_libraries(otf-learn PRIVATE otf_cli)

install(TARGETS otf-calibrate otf-learn RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The simulated rig: the operator model and the paper's experiments.
add_library(otf_sim STATIC sim/operator.cpp sim/experiments.cpp)
target_include_directories(otf_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(otf_sim PUBLIC otforce::otforce Eigen3::Eigen)

add_executable(otf-sim otf-sim/main.cpp)
target_link_libraries(otf-sim PRIVATE otf_cli otf_sim)
install(TARGETS otf-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
