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

# A sanitizer build (OTF_SANITIZE): AddressSanitizer with UndefinedBehaviorSanitizer (the asan
# and fuzz presets), or ThreadSanitizer (the tsan preset, whose tests are the threaded ones:
# label threads, tests/CMakeLists.txt). They cannot share a process. Whatever a sanitizer
# build skips (Valgrind, the ABI baseline, the wheel) tests OTF_SANITIZE, so both are covered.
option(OTF_SANITIZE "Build everything with the sanitizer named by OTF_SANITIZER" OFF)
set(OTF_SANITIZER address CACHE STRING "With OTF_SANITIZE: address (ASan and UBSan) or thread (TSan)")
set_property(CACHE OTF_SANITIZER PROPERTY STRINGS address thread)
set(OTF_TSAN OFF)
if(OTF_SANITIZE)
  if(OTF_SANITIZER STREQUAL "address")
    set(OTF_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all
        -fno-omit-frame-pointer)
  elseif(OTF_SANITIZER STREQUAL "thread")
    set(OTF_TSAN ON)
    set(OTF_SANITIZER_FLAGS -fsanitize=thread -fno-omit-frame-pointer)
  else()
    message(FATAL_ERROR "OTF_SANITIZER is '${OTF_SANITIZER}'; it takes address or thread")
  endif()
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
include(CMakeDependentOption)
include(CTest)

# What to build beyond libotforce. libotforce alone needs Eigen, NLopt, FFTW and OpenCV's
# core and imgproc; the drivers add libserialport, imgcodecs and videoio, the tools highgui.
# The tools and the bindings' tests use the drivers, so they are built only with them.
option(OTF_BUILD_DRIVERS "Build libotforce_drivers (libserialport, OpenCV imgcodecs/videoio)" ON)
cmake_dependent_option(OTF_BUILD_TOOLS "Build the command-line tools (OpenCV highgui)" ON
                       "OTF_BUILD_DRIVERS" OFF)
cmake_dependent_option(OTF_BUILD_BINDINGS "Build and test the Python, MATLAB/Octave and LabVIEW bindings" ON
                       "OTF_BUILD_DRIVERS" OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)  # the library's geometry, and the simulated rig's
# OpenCV: vision inside the library, cameras in the drivers, PNGs and videos in the tools.
# Debian's -dev packages of single modules ship no CMake package: find them directly.
find_path(OTF_OPENCV_INCLUDE opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
set(OTF_OPENCV_MODULES core imgproc)
if(OTF_BUILD_DRIVERS)
  list(APPEND OTF_OPENCV_MODULES imgcodecs videoio)
  find_package(nlohmann_json 3 REQUIRED)  # JSON in the tools and the sim: camera's scenes
endif()
if(OTF_BUILD_TOOLS)
  list(APPEND OTF_OPENCV_MODULES highgui)
endif()
foreach(module IN LISTS OTF_OPENCV_MODULES)
  string(TOUPPER ${module} name)
  find_library(OTF_OPENCV_${name} opencv_${module} REQUIRED)
endforeach()

# Installed programs and libraries find libotforce by a path relative to themselves, so an
# installed tree runs from any prefix it is moved to (tests/install/relocated.sh).
file(RELATIVE_PATH OTF_BIN_TO_LIB /p/${CMAKE_INSTALL_BINDIR} /p/${CMAKE_INSTALL_LIBDIR})
set(OTF_TOOL_RPATH "$ORIGIN/${OTF_BIN_TO_LIB}")

add_subdirectory(libotforce)
if(OTF_TSAN)
  # OpenCV's parallel loops on the calling thread: TSan cannot see TBB's synchronisation.
  target_sources(otforce PRIVATE tests/threads/opencv_serial.cpp)
endif()
find_package(PkgConfig REQUIRED)
if(OTF_BUILD_DRIVERS)
  add_subdirectory(drivers)
endif()
if(OTF_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(OTF_BUILD_BINDINGS)
  add_subdirectory(bindings)
endif()
add_subdirectory(docs)
if(SKBUILD)
  include(bindings/python/wheel.cmake)
endif()
if(BUILD_TESTING)
  # The suite exercises every part: a partial build (libotforce alone) is only built.
  if(OTF_BUILD_DRIVERS AND OTF_BUILD_TOOLS AND OTF_BUILD_BINDINGS)
    add_subdirectory(tests)
  else()
    message(STATUS "otforce: the test suite needs the drivers, the tools and the bindings; not adding it")
  endif()
endif()

install(FILES LICENSE README.md CHANGELOG.md docs/physics.md
        DESTINATION ${CMAKE_INSTALL_DOCDIR})
