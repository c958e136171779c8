# The test suite: Check unit tests, ABI convention tests, the install test and the tools.
# Labels: unit, abi, install, tools (ctest -L abi runs one group).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CHECK REQUIRED IMPORTED_TARGET check)
find_package(Threads REQUIRED)

set(OTF_PUBLIC_INCLUDE ${PROJECT_SOURCE_DIR}/libotforce/include)
set(OTF_GENERATED_INCLUDE ${PROJECT_BINARY_DIR}/libotforce/include)

function(otf_check_test name label source)
  add_executable(${name} ${source})
  target_include_directories(${name} PRIVATE support)
  target_link_libraries(${name} PRIVATE otforce::otforce PkgConfig::CHECK Threads::Threads m)
  add_test(NAME ${label}.${name} COMMAND ${name})
  set_tests_properties(${label}.${name} PROPERTIES LABELS ${label})
endfunction()

otf_check_test(test_errors unit unit/test_errors.c)
otf_check_test(test_physics unit unit/test_physics.c)
otf_check_test(test_frames unit unit/test_frames.c)
otf_check_test(test_old_struct abi abi/old_struct.c)

# The umbrella header compiles cleanly as C89, C99 and C++17.
set(OTF_HEADER_FLAGS -Wall -Wextra -pedantic -Werror -fsyntax-only
    -I${OTF_PUBLIC_INCLUDE} -I${OTF_GENERATED_INCLUDE})
foreach(std c89 c99)
  add_test(NAME abi.header_${std}
           COMMAND ${CMAKE_C_COMPILER} -std=${std} ${OTF_HEADER_FLAGS}
                   ${CMAKE_CURRENT_SOURCE_DIR}/abi/header_c.c)
endforeach()
add_test(NAME abi.header_cxx17
         COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 ${OTF_HEADER_FLAGS}
                 ${CMAKE_CURRENT_SOURCE_DIR}/abi/header_cxx.cpp)
add_test(NAME abi.header_lint
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/abi/header_lint.sh
                 ${OTF_PUBLIC_INCLUDE} ${OTF_GENERATED_INCLUDE})
add_test(NAME abi.symbols
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/abi/symbols.sh ${OTF_PUBLIC_INCLUDE}
                 ${PROJECT_SOURCE_DIR}/libotforce/otforce.map $<TARGET_FILE:otforce>)
set_tests_properties(abi.header_c89 abi.header_c99 abi.header_cxx17 abi.header_lint
                     abi.symbols PROPERTIES LABELS abi)

# An outside project finds the installed library by find_package and by pkg-config.
list(JOIN OTF_SANITIZER_FLAGS " " OTF_CONSUMER_FLAGS)
add_test(NAME install.consumer
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/install/consumer.sh ${PROJECT_BINARY_DIR}
                 ${CMAKE_CURRENT_SOURCE_DIR}/install/consumer
                 ${CMAKE_CURRENT_BINARY_DIR}/consumer-work ${CMAKE_C_COMPILER}
                 "${OTF_CONSUMER_FLAGS}")
set_tests_properties(install.consumer PROPERTIES LABELS install)

# otf-calibrate: results, exit codes and messages, as scripts rely on them.
set(OTF_EXPECT sh ${CMAKE_CURRENT_SOURCE_DIR}/tools/expect.sh)
function(otf_tool_test name code pattern)
  add_test(NAME tools.${name} COMMAND ${OTF_EXPECT} ${code} ${pattern} ${ARGN})
  set_tests_properties(tools.${name} PROPERTIES LABELS tools)
endfunction()
set(CALIBRATE $<TARGET_FILE:otf-calibrate>)
otf_tool_test(calibrate_viscosity 0 "\"viscosity_pa_s\": 0\\.0010015"
              ${CALIBRATE} viscosity --temperature-c 20 --json)
otf_tool_test(calibrate_faxen 0 "\"faxen_parallel\": 2\\.360[0-9]*, \"brenner_perpendicular\": 11\\.45"
              ${CALIBRATE} faxen --radius-um 1.75 --height-um 1.925 --json)
otf_tool_test(calibrate_limits 0 "\"max_velocity_um_s\": 42\\.3[0-9]*, \"stylus_speed_limit_mm_s\": 70\\.6[0-9]*, \"position_scale\": 1666\\.6"
              ${CALIBRATE} limits --json)
otf_tool_test(calibrate_table 0 "safe stage speed at height +42\\.368[0-9]* +um/s" ${CALIBRATE} limits)
otf_tool_test(calibrate_help 0 "^usage: otf-calibrate" ${CALIBRATE} --help)
otf_tool_test(calibrate_version 0 "^otf-calibrate \\(otforce\\) ${PROJECT_VERSION}$"
              ${CALIBRATE} --version)
otf_tool_test(calibrate_no_command 2 "no command given" ${CALIBRATE})
otf_tool_test(calibrate_unknown_command 2 "unknown command 'bogus'" ${CALIBRATE} bogus)
otf_tool_test(calibrate_unknown_option 2 "unknown option '--radius'" ${CALIBRATE} faxen --radius 1)
otf_tool_test(calibrate_missing_value 2 "needs a value" ${CALIBRATE} viscosity --temperature-c)
otf_tool_test(calibrate_not_a_number 2 "takes a number, not '1.7x'"
              ${CALIBRATE} faxen --radius-um 1.7x --height-um 2)
otf_tool_test(calibrate_missing_option 2 "faxen needs --height-um"
              ${CALIBRATE} faxen --radius-um 1.75)
otf_tool_test(calibrate_height_below_radius 3 "height_um \\(1\\.5\\) must exceed radius_um"
              ${CALIBRATE} faxen --radius-um 1.75 --height-um 1.5)
otf_tool_test(calibrate_hot_water 3 "0 to 100 C" ${CALIBRATE} viscosity --temperature-c 150)
otf_tool_test(calibrate_nan 3 "must be finite" ${CALIBRATE} viscosity --temperature-c nan)
otf_tool_test(calibrate_negative_radius 3 "radius_um is -1" ${CALIBRATE} limits --radius-um -1)
otf_tool_test(calibrate_bad_pixel 3 "pixel_size_um is 0" ${CALIBRATE} limits --pixel-size-um 0)

# The vision benchmark: not part of the default run (label bench, excluded by the test
# presets); `cmake --build --preset default --target bench` runs it at SNR 5, 20 and 100.
add_executable(bench_vision bench/bench_vision.c)
target_include_directories(bench_vision PRIVATE support)
target_link_libraries(bench_vision PRIVATE otforce::otforce m)
