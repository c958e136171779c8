cmake_minimum_required(VERSION 3.25)

project(otforce
  VERSION 0.1.0
  DESCRIPTION "Haptic guidance, trap calibration and rig control for optical tweezers"
  HOMEPAGE_URL "https://example.invalid/otforce"
  LANGUAGES C CXX)

set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(OTF_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(OTF_SANITIZE)
  set(OTF_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all
      -fno-omit-frame-pointer)
  add_compile_options(${OTF_SANITIZER_FLAGS})
  add_link_options(${OTF_SANITIZER_FLAGS})
endif()

option(OTF_FUZZ "Build the libFuzzer targets (needs clang; implies coverage instrumentation)" OFF)
set(OTF_FUZZ_SECONDS 20 CACHE STRING "How long each fuzz target runs under ctest")
if(OTF_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "OTF_FUZZ needs clang (use the fuzz preset)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  add_compile_options(-Wall -Wextra -Wpedantic -Wshadow)
endif()

include(GNUInstallDirs)
include(CTest)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)  # the library's geometry, and the simulated rig's
# OpenCV: vision inside the library, cameras in the drivers, PNGs and videos in the tools.
# Debian's -dev packages of single modules ship no CMake package: find them directly.
find_path(OTF_OPENCV_INCLUDE opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)  # JSON in the tools and the sim: camera's scenes
foreach(module core imgproc imgcodecs videoio highgui)
  string(TOUPPER ${module} name)
  find_library(OTF_OPENCV_${name} opencv_${module} REQUIRED)
endforeach()

add_subdirectory(libotforce)
find_package(PkgConfig REQUIRED)
add_subdirectory(drivers)
add_subdirectory(tools)
add_subdirectory(bindings)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
