# The test suite: Check unit tests, ABI convention tests, the install test and the tools.
# Labels: unit, abi, install, tools (ctest -L abi runs one group).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CHECK REQUIRED IMPORTED_TARGET check)
pkg_check_modules(CCD REQUIRED IMPORTED_TARGET ccd)  # an oracle for the contact geometry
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
otf_check_test(test_vision unit unit/test_vision.c)
# The segmentation's screen against every tile segmented (the detector's internals).
add_executable(test_vision_screen unit/test_vision_screen.cpp)
target_include_directories(test_vision_screen PRIVATE support)
target_link_libraries(test_vision_screen PRIVATE otforce_vision_objects otforce::otforce PkgConfig::CHECK Threads::Threads m)
add_test(NAME unit.test_vision_screen COMMAND test_vision_screen)
set_tests_properties(unit.test_vision_screen PROPERTIES LABELS unit)
# The disc fit's normal table and when it consults its caller's plausibility test.
add_executable(test_vision_fit unit/test_vision_fit.cpp)
target_include_directories(test_vision_fit PRIVATE support)
target_link_libraries(test_vision_fit PRIVATE otforce_vision_objects otforce::otforce PkgConfig::CHECK Threads::Threads m)
add_test(NAME unit.test_vision_fit COMMAND test_vision_fit)
set_tests_properties(unit.test_vision_fit PROPERTIES LABELS unit)
otf_check_test(test_tracker unit unit/test_tracker.c)
otf_check_test(test_old_struct abi abi/old_struct.c)
otf_check_test(test_learning unit unit/test_learning.c)
otf_check_test(test_trap unit unit/test_trap.c)
otf_check_test(test_calibration unit unit/test_calibration.c)
target_compile_definitions(test_calibration PRIVATE OTF_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
# FFTW synthesises traces with a prescribed (hydrodynamic) spectrum.
target_include_directories(test_calibration SYSTEM PRIVATE ${FFTW3_INCLUDE_DIR})
target_link_libraries(test_calibration PRIVATE ${FFTW3_LIB})
target_compile_definitions(test_learning PRIVATE OTF_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

# libotforce_drivers: the sim backends directly, the serial ones against otf-emu. The label
# is drivers unless a third argument names another.
function(otf_driver_test name source)
  set(label drivers)
  if(ARGC GREATER 2)
    set(label ${ARGV2})
  endif()
  otf_check_test(${name} ${label} ${source})
  target_link_libraries(${name} PRIVATE otforce::otforce_drivers)
  target_compile_definitions(${name} PRIVATE OTF_EMU_PATH="$<TARGET_FILE:otf-emu>")
  add_dependencies(${name} otf-emu)
endfunction()
otf_driver_test(test_stage_sim drivers/test_stage_sim.c)
otf_driver_test(test_stage_serial drivers/test_stage_serial.c)

# A stand-in for OpenHaptics' libHD.so, so the openhaptics: backend runs its real dlopen path.
add_library(fake_hd SHARED support/fake_hd.c)
set_target_properties(fake_hd PROPERTIES OUTPUT_NAME HD LIBRARY_OUTPUT_DIRECTORY
                      ${CMAKE_CURRENT_BINARY_DIR}/fake-hd)
target_link_libraries(fake_hd PRIVATE Threads::Threads m)
otf_driver_test(test_haptic drivers/test_haptic.c)
otf_driver_test(test_camera drivers/test_camera.c)
otf_driver_test(test_sim drivers/test_sim.c)
# The LabVIEW-style program: the session on the drivers' sim: devices, subset calls only.
otf_driver_test(test_labview_session unit/test_labview_session.c unit)
# A stand-in for comedilib's libcomedi.so.0, so the comedi: detector runs its real dlopen
# path; its calls are declared by comedilib.h, so their signatures are comedilib's.
add_library(fake_comedi SHARED support/fake_comedi.c)
set_target_properties(fake_comedi PROPERTIES OUTPUT_NAME comedi LIBRARY_OUTPUT_DIRECTORY
                      ${CMAKE_CURRENT_BINARY_DIR}/fake-comedi)
target_include_directories(fake_comedi SYSTEM PRIVATE ${COMEDI_INCLUDE_DIRS})
target_link_libraries(fake_comedi PRIVATE Threads::Threads m)
otf_driver_test(test_detector drivers/test_detector.c)
target_compile_definitions(test_detector PRIVATE FAKE_COMEDI_PATH="$<TARGET_FILE:fake_comedi>")
target_link_libraries(test_detector PRIVATE ${CMAKE_DL_LIBS})
add_dependencies(test_detector fake_comedi)
otf_driver_test(test_roi_detector drivers/test_roi_detector.c)
target_compile_definitions(test_roi_detector PRIVATE OTF_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
target_compile_definitions(test_camera PRIVATE OTF_STACKS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
# Every exchange row of docs/protocols/ against the driver (its internals, through a scripted
# link) and against otf-emu; the OpenHaptics rows against the stand-in libHD's call log.
add_executable(test_conformance drivers/test_conformance.cpp)
target_include_directories(test_conformance PRIVATE support)
target_link_libraries(test_conformance PRIVATE otforce_drivers_objects otf_internal PkgConfig::CHECK Threads::Threads
                      ${CMAKE_DL_LIBS} m)
target_compile_definitions(test_conformance PRIVATE OTF_EMU_PATH="$<TARGET_FILE:otf-emu>"
                           FAKE_HD_PATH="$<TARGET_FILE:fake_hd>"
                           OTF_PROTOCOLS_DIR="${PROJECT_SOURCE_DIR}/docs/protocols")
add_dependencies(test_conformance otf-emu fake_hd)
add_test(NAME drivers.test_conformance COMMAND test_conformance)
set_tests_properties(drivers.test_conformance PROPERTIES LABELS drivers)
target_compile_definitions(test_haptic PRIVATE FAKE_HD_PATH="$<TARGET_FILE:fake_hd>")
target_link_libraries(test_haptic PRIVATE ${CMAKE_DL_LIBS})
add_dependencies(test_haptic fake_hd)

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

# libotforce_drivers is held to the same rules, with its own headers and version script.
set(OTF_DRIVERS_INCLUDE ${PROJECT_SOURCE_DIR}/drivers/include)
foreach(std c89 c99)
  add_test(NAME abi.drivers_header_${std}
           COMMAND ${CMAKE_C_COMPILER} -std=${std} ${OTF_HEADER_FLAGS} -I${OTF_DRIVERS_INCLUDE}
                   ${CMAKE_CURRENT_SOURCE_DIR}/abi/drivers_header.c)
endforeach()
add_test(NAME abi.drivers_header_cxx17
         COMMAND ${CMAKE_CXX_COMPILER} -x c++ -std=c++17 ${OTF_HEADER_FLAGS} -I${OTF_DRIVERS_INCLUDE}
                 ${CMAKE_CURRENT_SOURCE_DIR}/abi/drivers_header.c)
add_test(NAME abi.drivers_header_lint
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/abi/header_lint.sh
                 ${OTF_DRIVERS_INCLUDE} ${OTF_GENERATED_INCLUDE})
add_test(NAME abi.drivers_symbols
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/abi/symbols.sh ${OTF_DRIVERS_INCLUDE}
                 ${PROJECT_SOURCE_DIR}/drivers/otforce_drivers.map
                 $<TARGET_FILE:otforce_drivers>)
# comedi: loads libcomedi at run time: the drivers library must not need it to load.
add_test(NAME abi.drivers_no_comedi_link
         COMMAND sh -c "readelf -d \"$1\" | grep NEEDED; ! readelf -d \"$1\" | grep -q 'NEEDED.*libcomedi'"
                 sh $<TARGET_FILE:otforce_drivers>)
set_tests_properties(abi.drivers_header_c89 abi.drivers_header_c99 abi.drivers_header_cxx17
                     abi.drivers_header_lint abi.drivers_symbols abi.drivers_no_comedi_link PROPERTIES LABELS abi)

# An outside project finds the installed library by find_package and by pkg-config.
list(JOIN OTF_SANITIZER_FLAGS " " OTF_CONSUMER_FLAGS)
add_test(NAME install.consumer
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/install/consumer.sh ${PROJECT_BINARY_DIR}
                 ${CMAKE_CURRENT_SOURCE_DIR}/install/consumer
                 ${CMAKE_CURRENT_BINARY_DIR}/consumer-work ${CMAKE_C_COMPILER}
                 "${OTF_CONSUMER_FLAGS}")
# The installed tree, moved to another prefix, runs every tool with a clean environment.
add_test(NAME install.relocated
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/install/relocated.sh ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/relocated-work ${PROJECT_VERSION})
set_tests_properties(install.consumer install.relocated PROPERTIES LABELS install)
# libotforce alone builds without the drivers' and tools' dependencies. It builds next to
# this build directory, at its depth, so that ccache serves the objects built here; the
# sanitizer presets leave it to the default one.
if(NOT OTF_SANITIZE)
  add_test(NAME install.libotforce_only
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/install/libotforce_only.sh ${PROJECT_SOURCE_DIR}
                   ${PROJECT_BINARY_DIR}-libotforce-only ${CMAKE_BUILD_TYPE}
                   ${CMAKE_C_COMPILER} ${CMAKE_CXX_COMPILER} "${CMAKE_CXX_COMPILER_LAUNCHER}")
  set_tests_properties(install.libotforce_only PROPERTIES LABELS install)
endif()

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
otf_tool_test(calibrate_nan 2 "--temperature-c takes a number, not 'nan': it is not a finite number" ${CALIBRATE} viscosity --temperature-c nan)
otf_tool_test(calibrate_negative_radius 3 "radius_um is -1" ${CALIBRATE} limits --radius-um -1)
otf_tool_test(calibrate_bad_pixel 3 "pixel_size_um is 0" ${CALIBRATE} limits --pixel-size-um 0)

otf_check_test(test_guidance unit unit/test_guidance.c)
otf_check_test(test_scene unit unit/test_scene.c)
target_link_libraries(test_scene PRIVATE PkgConfig::CCD)
otf_check_test(test_governor unit unit/test_governor.c)
otf_check_test(test_planner unit unit/test_planner.c)
otf_check_test(test_metrics unit unit/test_metrics.c)
otf_check_test(test_teleop unit unit/test_teleop.c)
otf_check_test(test_session unit unit/test_session.c)
otf_check_test(test_session_alloc unit unit/test_session_alloc.c)
otf_check_test(test_session_threads unit unit/test_session_threads.c)
otf_check_test(test_feedback unit unit/test_feedback.c)

# Valgrind's leak check of the tools, on their success and their error paths (the asan
# preset runs them under LeakSanitizer as well).
find_program(OTF_VALGRIND valgrind)
if(OTF_VALGRIND AND NOT OTF_SANITIZE)
  set(OTF_LEAKCHECK ${OTF_VALGRIND} --quiet --leak-check=full --errors-for-leak-kinds=definite,indirect
      --error-exitcode=99)
  otf_tool_test(leak_calibrate_limits 0 "max_velocity_um_s" ${OTF_LEAKCHECK} ${CALIBRATE} limits --json)
  otf_tool_test(leak_calibrate_bad_input 3 "must exceed" ${OTF_LEAKCHECK} ${CALIBRATE} faxen
                --radius-um 2 --height-um 1)
  otf_tool_test(leak_bench_guidance 0 "guidance_tick" ${OTF_LEAKCHECK}
                $<TARGET_FILE:otf-bench-guidance> --quick --min-seconds 0.001)
  set_tests_properties(tools.leak_calibrate_limits tools.leak_calibrate_bad_input
                       tools.leak_bench_guidance PROPERTIES LABELS "tools;leak")
endif()

# The guidance benchmark runs (briefly) and prints its JSON; timing is not judged here.
otf_tool_test(bench_guidance_quick 0 "\"benchmark\": \"guidance_tick\".*\"obstacles\": 1000"
              $<TARGET_FILE:otf-bench-guidance> --quick)
otf_tool_test(bench_guidance_usage 2 "unknown option" $<TARGET_FILE:otf-bench-guidance> --fast)

# Each library's ABI against its committed baseline (tools/abi-baseline): any change to an
# existing function or type fails; added functions do not. A sanitizer build is not the
# shipped ABI, so it skips the check.
find_program(OTF_ABIDIFF abidiff)
if(OTF_ABIDIFF AND NOT OTF_SANITIZE)
  add_test(NAME abi.baseline
           COMMAND ${OTF_ABIDIFF} --no-added-syms --exported-interfaces-only
                   ${PROJECT_SOURCE_DIR}/libotforce/abi/otforce.abi $<TARGET_FILE:otforce>)
  add_test(NAME abi.baseline_drivers
           COMMAND ${OTF_ABIDIFF} --no-added-syms --exported-interfaces-only
                   ${PROJECT_SOURCE_DIR}/libotforce/abi/otforce_drivers.abi
                   $<TARGET_FILE:otforce_drivers>)
  set_tests_properties(abi.baseline abi.baseline_drivers PROPERTIES LABELS abi)
endif()

# libFuzzer targets (the fuzz preset). Each runs for OTF_FUZZ_SECONDS under ctest, starting
# from its seed corpus in tests/data/fuzz/<target>, which also holds every input that once
# crashed it, so each run replays them all first.
if(OTF_FUZZ)
  add_custom_target(fuzz)
  function(otf_fuzz_target name source)
    add_executable(${name} ${source})
    target_link_libraries(${name} PRIVATE otforce::otforce)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fuzz ${name})
    set(work ${CMAKE_CURRENT_BINARY_DIR}/fuzz-corpus/${name})
    file(MAKE_DIRECTORY ${work})
    add_test(NAME fuzz.${name}
             COMMAND ${name} -max_total_time=${OTF_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
                     -print_final_stats=1 ${work} ${PROJECT_SOURCE_DIR}/tests/data/fuzz/${name})
    set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz)
  endfunction()
  otf_fuzz_target(fuzz_capi fuzz/fuzz_capi.cpp)
  otf_fuzz_target(fuzz_vision fuzz/fuzz_vision.cpp)
  otf_fuzz_target(fuzz_csv fuzz/fuzz_csv.cpp)
  target_link_libraries(fuzz_csv PRIVATE otf_readers)
  otf_fuzz_target(fuzz_device_uri fuzz/fuzz_device_uri.cpp)
  target_link_libraries(fuzz_device_uri PRIVATE otforce::otforce_drivers)
  otf_fuzz_target(fuzz_camera_files fuzz/fuzz_camera_files.cpp)
  target_link_libraries(fuzz_camera_files PRIVATE otforce::otforce_drivers otf_vision_scene)
  otf_fuzz_target(fuzz_task_json fuzz/fuzz_task_json.cpp)
  target_link_libraries(fuzz_task_json PRIVATE otf_teleop_task)
  # The serial readers and backends are internal to the drivers: these link their objects.
  otf_fuzz_target(fuzz_serial_ascii fuzz/fuzz_serial_ascii.cpp)
  target_link_libraries(fuzz_serial_ascii PRIVATE otforce_drivers_objects otf_internal)
  otf_fuzz_target(fuzz_serial_replies fuzz/fuzz_serial_replies.cpp)
  target_link_libraries(fuzz_serial_replies PRIVATE otforce_drivers_objects otf_internal)
endif()
# The data commands on the example files in tests/data (known truth, tests/data/README.md).
set(DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)
set(LEARN $<TARGET_FILE:otf-learn>)
set(ESCAPE_ARGS escape ${DATA}/ramps.csv --radius-um 1.75 --temperature-c 20 --height-um 1.925)
otf_tool_test(calibrate_escape 0
              "\"escape_velocity_um_s\": (9[5-9]|10[0-4])\\.[0-9]+.*\"stiffness_pN_per_um\": (9\\.[5-9]|10\\.[0-4])[0-9]*.*\"faxen_factor\": 2\\.360.*\"haptic_damping_Ns_per_mm\": 0\\.005"
              ${CALIBRATE} ${ESCAPE_ARGS} --json)
otf_tool_test(calibrate_escape_plot 0 "escape speed \\(median\\) +9[0-9]\\.[0-9]+ +um/s"
              ${CALIBRATE} ${ESCAPE_ARGS} --plot ${CMAKE_CURRENT_BINARY_DIR}/escape.png)
otf_tool_test(calibrate_escape_logistic 0 "\"escape_velocity_spread_um_s\": "
              ${CALIBRATE} ${ESCAPE_ARGS} --distribution logistic --json)
# Every ramp escapes in the same leg of a stepped ramp: no spread to fit, said as such.
otf_tool_test(calibrate_escape_one_leg 1 "every ramp that escaped \\(3 of 3\\) did so at the same stage speed, 60 um/s, so the spread of escape speeds cannot be fitted: record the ramps with a finer speed step"
              ${CALIBRATE} escape ${DATA}/one_leg_ramps.csv --radius-um 1.75 --temperature-c 20 --height-um 1.925)
otf_tool_test(calibrate_escape_bad_distribution 2 "--distribution takes 'normal' or 'logistic'"
              ${CALIBRATE} ${ESCAPE_ARGS} --distribution weibull)
otf_tool_test(calibrate_escape_negative_radius 3 "radius_um is -1"
              ${CALIBRATE} escape ${DATA}/ramps.csv --radius-um -1 --temperature-c 20 --height-um 1.925)
otf_tool_test(calibrate_escape_height_below_radius 3 "height_um \\(1\\.5\\) must exceed radius_um"
              ${CALIBRATE} escape ${DATA}/ramps.csv --radius-um 1.75 --temperature-c 20 --height-um 1.5)
otf_tool_test(calibrate_escape_fractional_ramp 3 "fractional_ramp\\.csv:2, column ramp: 1\\.5 is not a whole number"
              ${CALIBRATE} escape ${DATA}/bad/fractional_ramp.csv --radius-um 1.75 --temperature-c 20 --height-um 1.925)
otf_tool_test(calibrate_escape_wrong_columns 3 "trials\\.csv:1: missing column 'ramp'"
              ${CALIBRATE} escape ${DATA}/trials.csv --radius-um 1.75 --temperature-c 20 --height-um 1.925)
otf_tool_test(calibrate_escape_no_file 2 "escape needs an input file"
              ${CALIBRATE} escape --radius-um 1.75)
otf_tool_test(calibrate_escape_missing_file 3 "nonexistent\\.csv: cannot open"
              ${CALIBRATE} escape ${DATA}/nonexistent.csv --radius-um 1.75 --temperature-c 20 --height-um 1.925)
otf_tool_test(calibrate_heights 0
              "\"bulk_escape_velocity_um_s\": (9[7-9]|10[0-2])\\.[0-9]+.*\"height_offset_um\": 1\\.[4-7][0-9]*.*\"rms_residual_um_s\": "
              ${CALIBRATE} heights ${DATA}/heights.csv --radius-um 1.75 --json)
otf_tool_test(calibrate_heights_plot 0 "height offset of the focus +1\\.[0-9]+ +um"
              ${CALIBRATE} heights ${DATA}/heights.csv --radius-um 1.75 --plot ${CMAKE_CURRENT_BINARY_DIR}/heights.png)
otf_tool_test(calibrate_heights_negative_speed 3 "negative_speed\\.csv:3, column escape_velocity_um_s: -60 must be positive"
              ${CALIBRATE} heights ${DATA}/bad/negative_speed.csv --radius-um 1.75)
otf_tool_test(calibrate_psd 0
              "\"stiffness_pN_per_um\": (9\\.|10\\.)[0-9]+, \"stiffness_err_pN_per_um\": 0\\.[0-9]+, \"corner_frequency_hz\": (4[5-9]|5[0-2])\\.[0-9]+.*\"y_stiffness_pN_per_um\": 1[12]\\.[0-9]+"
              ${CALIBRATE} psd ${DATA}/trace.csv --sample-rate-hz 5000 --radius-um 1.75 --temperature-c 20 --json)
otf_tool_test(calibrate_psd_plot 0 "corner frequency +4[0-9]\\.[0-9]+ +Hz"
              ${CALIBRATE} psd ${DATA}/trace.csv --sample-rate-hz 5000 --radius-um 1.75 --temperature-c 20
              --plot ${CMAKE_CURRENT_BINARY_DIR}/psd.png)
otf_tool_test(calibrate_psd_height_below_radius 3 "height_um \\(1\\) must exceed radius_um"
              ${CALIBRATE} psd ${DATA}/trace.csv --sample-rate-hz 5000 --radius-um 1.75 --temperature-c 20 --height-um 1)
otf_tool_test(calibrate_psd_too_few 3 "at least 256 samples"
              ${CALIBRATE} psd ${DATA}/bad/short_trace.csv --sample-rate-hz 5000 --radius-um 1.75 --temperature-c 20)
otf_tool_test(calibrate_psd_blur_too_long 3 "longer than the frame interval"
              ${CALIBRATE} psd ${DATA}/trace.csv --sample-rate-hz 5000 --radius-um 1.75 --temperature-c 20 --camera-exposure-s 0.01)
# (trace.csv is plain OU data, so the hydrodynamic model need not return its 10 pN/um;
# unit.test_calibration checks recovery on a trace with the hydrodynamic spectrum.)
otf_tool_test(calibrate_psd_hydrodynamic 0 "\"stiffness_pN_per_um\": [0-9.]+, "
              ${CALIBRATE} psd ${DATA}/trace.csv --sample-rate-hz 5000 --radius-um 1.75 --temperature-c 20 --hydrodynamic --json)
otf_tool_test(calibrate_psd_hydrodynamic_near_glass 3 "hydrodynamic correction is modelled for point-sampled"
              ${CALIBRATE} psd ${DATA}/trace.csv --sample-rate-hz 5000 --radius-um 1.75 --temperature-c 20 --hydrodynamic --height-um 3)
otf_tool_test(calibrate_flag_of_another_command 2 "unknown option '--hydrodynamic'"
              ${CALIBRATE} faxen --radius-um 1.75 --height-um 2 --hydrodynamic)
otf_tool_test(calibrate_psd_needs_rate 2 "psd needs --sample-rate-hz"
              ${CALIBRATE} psd ${DATA}/trace.csv --radius-um 1.75 --temperature-c 20)

# otf-learn
otf_tool_test(learn_json 0
              "\"a\": 0\\.5[0-9]*, .*\"b\": 0\\.2[0-9]*, .*\"c\": 0\\.5[0-9]*, .*\"r2\": 0\\.9[0-9]*, \"steady_state_trial\": 1[2-5], "
              ${LEARN} ${DATA}/trials.csv --json)
otf_tool_test(learn_table_and_plot 0 "steady-state trial +1[2-5]"
              ${LEARN} ${DATA}/trials.csv --plot ${CMAKE_CURRENT_BINARY_DIR}/learn.png)
otf_tool_test(learn_tolerance 0 "\"steady_state_trial\": [5-9], "
              ${LEARN} ${DATA}/trials.csv --tolerance 0.2 --json)
otf_tool_test(learn_help 0 "^usage: otf-learn" ${LEARN} --help)
otf_tool_test(learn_version 0 "^otf-learn \\(otforce\\) ${PROJECT_VERSION}$" ${LEARN} --version)
otf_tool_test(learn_no_file 2 "otf-learn needs an input file" ${LEARN} --json)
otf_tool_test(learn_bad_tolerance 2 "--tolerance takes a number between 0 and 1 \\(exclusive\\), not 2" ${LEARN} ${DATA}/trials.csv --tolerance 2)
otf_tool_test(learn_plot_not_png 2 "ending in \\.png" ${LEARN} ${DATA}/trials.csv --plot out.jpg)
otf_tool_test(learn_missing_column 3 "missing_column\\.csv:1: missing column 'value'"
              ${LEARN} ${DATA}/bad/missing_column.csv)
otf_tool_test(learn_text_in_number 3 "text_in_number\\.csv:3, column 2 \\(value\\): 'abc' is not a number"
              ${LEARN} ${DATA}/bad/text_in_number.csv)
otf_tool_test(learn_nan 3 "nan\\.csv:3, column 2 \\(value\\): 'nan' is not a finite number"
              ${LEARN} ${DATA}/bad/nan.csv)
otf_tool_test(learn_extra_field 3 "extra_field\\.csv:3: 3 fields. the header has 2"
              ${LEARN} ${DATA}/bad/extra_field.csv)
otf_tool_test(learn_directory 3 "data/bad: is a directory" ${LEARN} ${DATA}/bad)
otf_tool_test(learn_empty 3 "empty\\.csv: the file is empty" ${LEARN} ${DATA}/bad/empty.csv)
otf_tool_test(learn_too_few 3 "too_few\\.csv: 3 distinct trials. the fit needs at least 4"
              ${LEARN} ${DATA}/bad/too_few.csv)
# A straight line has no exponential decay: the best estimate goes to stderr, exit 1.
otf_tool_test(learn_not_converged 1 "did not converge"
              ${LEARN} ${DATA}/bad/straight_line.csv --json)

# Every file format and text dialect the calibration tools read, and the bad ones; the
# files are made in the build tree (make_test_files, and numpy's own writer for .npy/.npz).
find_package(HDF5 REQUIRED COMPONENTS C)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
add_executable(make_test_files support/make_test_files.c)
target_include_directories(make_test_files PRIVATE support)
target_include_directories(make_test_files SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(make_test_files PRIVATE otforce::otforce ${HDF5_C_LIBRARIES} PkgConfig::MATIO m)
add_test(NAME tools.readers
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/tools/readers.sh ${CMAKE_CURRENT_SOURCE_DIR}/tools/expect.sh
                 $<TARGET_FILE:otf-calibrate> $<TARGET_FILE:otf-learn> $<TARGET_FILE:make_test_files>
                 ${OTF_PYTHON} ${DATA} ${CMAKE_CURRENT_BINARY_DIR}/readers)
set_tests_properties(tools.readers PROPERTIES LABELS tools TIMEOUT 300 FIXTURES_SETUP calibration_files)

# Calibrations of the generated traces (tools.readers makes them): a photodiode in volts,
# the same fitted without the diode model, an active calibration, nonsense.
set(FILES ${CMAKE_CURRENT_BINARY_DIR}/readers)
set(DIODE_ARGS psd ${FILES}/diode_V.csv --sample-rate-hz 50000 --radius-um 0.5 --temperature-c 20 --units V)
function(otf_files_test name code pattern)
  otf_tool_test(${name} ${code} ${pattern} ${ARGN})
  set_tests_properties(tools.${name} PROPERTIES FIXTURES_REQUIRED calibration_files)
endfunction()
otf_files_test(calibrate_psd_diode_volts 0
  "^\\{\"detector\": \"diode\", \"units\": \"V\", .*\"stiffness_pN_per_um\": (9[89]|10[0-2])\\..*\"displacement_sensitivity_um_per_V\": 0\\.(79|80)[0-9]*, .*\"diode_frequency_hz\": (6[5-9]|7[0-4])[0-9][0-9]\\..*\"diode_alpha\": 0\\.4[4-6].*\"chi2_per_dof\": (0\\.9|1\\.0).*\"warnings\": \\[\\]\\}$"
  ${CALIBRATE} ${DIODE_ARGS} --json)
otf_files_test(calibrate_psd_diode_as_none 1
  "x: chi2 per degree of freedom is [0-9.]+ \\(above 3\\): the model does not describe this spectrum"
  ${CALIBRATE} ${DIODE_ARGS} --detector none)
otf_files_test(calibrate_psd_fixed_diode 0 "\"diode_frequency_hz\": 7000, \"diode_frequency_err_hz\": 0, \"diode_alpha\": 0\\.45, \"diode_alpha_err\": 0,"
  ${CALIBRATE} ${DIODE_ARGS} --diode-frequency-hz 7000 --diode-alpha 0.45 --json)
otf_files_test(calibrate_psd_diode_plot 0 "displacement sensitivity Rd +0\\.[78]"
  ${CALIBRATE} ${DIODE_ARGS} --plot ${CMAKE_CURRENT_BINARY_DIR}/psd-diode.png)
otf_files_test(calibrate_active 0
  "\"stiffness_pN_per_um\": (9[4-9]|10[0-6])\\..*\"displacement_sensitivity_um_per_V\": 0\\.(7[7-9]|8[0-2]).*\"drag_pN_s_per_um\": 0\\.00(9[4-9]|10[0-6]).*\"drive_frequency_hz\": 3(1\\.99|2\\.00)[0-9]*, \"drive_amplitude_um\": 0\\.1(49|50)"
  ${CALIBRATE} active ${FILES}/active_V.csv --sample-rate-hz 50000 --radius-um 0.4 --viscosity-pa-s 0.0012 --temperature-c 20 --units V --json)
otf_files_test(calibrate_active_needs_drive 2 "active needs the stage's drive: a stage_um column"
  ${CALIBRATE} active ${FILES}/diode_V.csv --sample-rate-hz 50000 --radius-um 0.5 --temperature-c 20 --units V)
otf_files_test(calibrate_white_noise 1 "x: the corner frequency [0-9.e+]+ Hz lies outside the fitted band.*which is not a calibration"
  ${CALIBRATE} psd ${FILES}/white.csv --sample-rate-hz 1000 --radius-um 1.75 --temperature-c 20)
otf_files_test(calibrate_spike 1 "which is not a calibration"
  ${CALIBRATE} psd ${FILES}/spike.csv --sample-rate-hz 1000 --radius-um 1.75 --temperature-c 20)
otf_tool_test(calibrate_psd_above_nyquist 2 "--fit-max-hz 3000 is above the Nyquist frequency of 5000 Hz sampling: use at most 2500 Hz"
  ${CALIBRATE} psd ${DATA}/trace.csv --sample-rate-hz 5000 --radius-um 1.75 --temperature-c 20 --fit-max-hz 3000)
otf_tool_test(calibrate_psd_few_blocks 2 "--block-length 16384 leaves 2 blocks of this 32768-sample trace, and the fit averages at least 4: use --block-length 8192 or less"
  ${CALIBRATE} psd ${DATA}/trace.csv --sample-rate-hz 5000 --radius-um 1.75 --temperature-c 20 --block-length 16384)
# Four blocks are enough: the same trace in blocks of 8192 is a calibration.
otf_tool_test(calibrate_psd_four_blocks 0 "\"blocks\": 4,"
  ${CALIBRATE} psd ${DATA}/trace.csv --sample-rate-hz 5000 --radius-um 1.75 --temperature-c 20 --block-length 8192 --json)
otf_tool_test(calibrate_psd_diode_needs_detector 2 "--diode-frequency-hz and --diode-alpha fix the photodiode model: they need --detector diode"
  ${CALIBRATE} psd ${DATA}/trace.csv --sample-rate-hz 5000 --radius-um 1.75 --temperature-c 20 --diode-alpha 0.3)
otf_tool_test(calibrate_psd_bad_units 2 "--units takes um, nm or V, not 'mV'"
  ${CALIBRATE} psd ${DATA}/trace.csv --sample-rate-hz 5000 --radius-um 1.75 --temperature-c 20 --units mV)
otf_tool_test(calibrate_psd_volts_column 3 "missing column 'x_v' in the header, which has: x_um, y_um"
  ${CALIBRATE} psd ${DATA}/trace.csv --sample-rate-hz 5000 --radius-um 1.75 --temperature-c 20 --units V)
otf_tool_test(calibrate_escape_threshold_zero 2 "--threshold-um takes a number from 1e-06 to 1000, not 0"
  ${CALIBRATE} ${ESCAPE_ARGS} --threshold-um 0)
otf_tool_test(calibrate_escape_threshold_hex 2 "--threshold-um takes a number, not '0x14': it is not a decimal number"
  ${CALIBRATE} ${ESCAPE_ARGS} --threshold-um 0x14)
# 1e-323 is a finite (subnormal) double, not "not a finite number".
otf_tool_test(calibrate_subnormal_option 0 "\"viscosity_pa_s\": 0\\.0017"
  ${CALIBRATE} viscosity --temperature-c 1e-323 --json)
# A non-finite result is null in the JSON, with a warning (c < 0: no steady state).
otf_tool_test(learn_null_not_nan 0 "\"steady_state_x\": null, .*\"warnings\": \\[\"steady_state_x is not a finite number \\(nan\\). it is reported as null\"\\]"
  ${LEARN} ${DATA}/bad/negative_asymptote.csv --json)

# Outside data: the C-Trap photodiode trace pylake ships (tests/data/real/README.md), where
# pylake (and LUMICKS' Bluelake, which calibrates with pylake) report 171.5 +- 8.4 pN/um,
# Rd 7.254 +- 0.126 um/V: ours must agree within pylake's standard error. Without the
# diode's filter the same trace gives 82.4 pN/um, which is refused.
set(CTRAP_ARGS psd ${DATA}/real/pylake_reference_trace.npz:arr_0 --sample-rate-hz 78125 --radius-um 2.2
    --temperature-c 20 --viscosity-pa-s 0.001002 --units V --fit-min-hz 100 --fit-max-hz 23000)
otf_tool_test(calibrate_real_ctrap 0
  "\"stiffness_pN_per_um\": 1(6[3-9]|7[0-9])\\.[0-9]+, .*\"displacement_sensitivity_um_per_V\": 7\\.(1[3-9]|2|3[0-7])[0-9]*, .*\"force_sensitivity_pN_per_V\": 12[0-9][0-9]\\..*\"warnings\": \\[\\]"
  ${CALIBRATE} ${CTRAP_ARGS} --json)
# With the hydrodynamic model (and the diode's filter on every alias image) pylake 1.8.0
# gives 195.4 +- 8.1 pN/um and Rd 6.981 +- 0.103 um/V on the same trace (its
# hydrodynamically_correct=True, bead 1050 and water 998.2 kg/m^3).
otf_tool_test(calibrate_real_ctrap_hydrodynamic 0
  "\"stiffness_pN_per_um\": (18[7-9]|19[0-9]|20[0-3])\\.[0-9]+, .*\"displacement_sensitivity_um_per_V\": (6\\.(8[8-9]|9)|7\\.0[0-8])[0-9]*, "
  ${CALIBRATE} ${CTRAP_ARGS} --hydrodynamic --json)
otf_tool_test(calibrate_real_ctrap_without_diode 1 "x: chi2 per degree of freedom is 7\\.[0-9]+ \\(above 3\\)"
  ${CALIBRATE} ${CTRAP_ARGS} --detector none)
# The same trace through pylake itself, where build/pylake-venv exists (made by
# `cmake --build --preset default --target compare-pylake`); skipped elsewhere.
if(Python3_Interpreter_FOUND OR OTF_PYTHON)
  add_test(NAME peers.compare_pylake
           COMMAND ${OTF_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/bench/compare_pylake.py
                   --calibrate $<TARGET_FILE:otf-calibrate> --library $<TARGET_FILE:otforce>
                   --venv ${PROJECT_SOURCE_DIR}/build/pylake-venv --no-speed)
  set_tests_properties(peers.compare_pylake PROPERTIES LABELS peers SKIP_RETURN_CODE 77)
endif()

# The generator of the example files in tests/data (run by hand; its outputs are committed).
add_executable(make_example_data support/make_example_data.c)
target_include_directories(make_example_data PRIVATE support)
target_link_libraries(make_example_data PRIVATE otforce::otforce PkgConfig::CHECK m)

# Benchmarks print JSON with a baseline from the same run; the figures are read by people
# (README), never asserted. ctest only checks that the benchmark runs and prints its keys.
add_executable(bench_calibration bench/bench_calibration.c)
target_include_directories(bench_calibration PRIVATE support)
target_link_libraries(bench_calibration PRIVATE otforce::otforce PkgConfig::CHECK m)
add_test(NAME bench.calibration_runs
         COMMAND ${OTF_EXPECT} 0 "\"learning_fit_20_points_us\": [0-9.]+, .*\"psd_calibration_1e6_samples_ms\": [0-9.]+"
                 $<TARGET_FILE:bench_calibration> 1)
set_tests_properties(bench.calibration_runs PROPERTIES LABELS bench)
# The calibration tools as whole processes (start-up, psd on 10^6 samples with reading),
# beside a floor program of the same run. `--target bench-tools` prints the full run.
add_executable(startup_baseline bench/startup_baseline.c)
target_link_libraries(startup_baseline PRIVATE otforce::otforce)
set(BENCH_TOOLS_ARGS ${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_tools.py --calibrate $<TARGET_FILE:otf-calibrate>
    --learn $<TARGET_FILE:otf-learn> --baseline $<TARGET_FILE:startup_baseline>
    --work ${CMAKE_CURRENT_BINARY_DIR}/bench-tools)
add_test(NAME bench.tools_runs
         COMMAND ${OTF_EXPECT} 0 "\"calibrate_version_ms\": [0-9.]+, .*\"calibrate_psd_1e6_ms\": [0-9.]+"
                 ${OTF_PYTHON} ${BENCH_TOOLS_ARGS} --repeats 3)
set_tests_properties(bench.tools_runs PROPERTIES LABELS bench)
add_custom_target(bench-tools COMMAND ${OTF_PYTHON} ${BENCH_TOOLS_ARGS} --repeats 21
                  DEPENDS otf-calibrate otf-learn startup_baseline USES_TERMINAL)
# The haptic loop with and without real-time priority, on an idle machine and with every
# core busy (README, Reliability); ctest runs it briefly, `--target bench-haptic-load` in full.
if(NOT OTF_SANITIZE)  # a sanitizer's slowdown is not the loop's timing
  add_test(NAME bench.haptic_load_runs
           COMMAND ${OTF_EXPECT} 0 "\"busy_no_realtime\": {.*\"lost_periods\": [0-9]+"
                   ${OTF_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_haptic_load.py
                   --teleop $<TARGET_FILE:otf-teleop> --seconds 1 --busy 1)
  set_tests_properties(bench.haptic_load_runs PROPERTIES LABELS bench TIMEOUT 120)
endif()
add_custom_target(bench-haptic-load
                  COMMAND ${OTF_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_haptic_load.py
                          --teleop $<TARGET_FILE:otf-teleop> --seconds 10
                  DEPENDS otf-teleop USES_TERMINAL)
# The camera region of interest as the position detector at 1000 frames/s: a frame's work,
# and the rate in real time as the machine is and with every core busy (README, Measured
# trap force); ctest runs it briefly, `--target bench-roi-detector` in full.
add_executable(bench_roi_detector bench/bench_roi_detector.c)
target_include_directories(bench_roi_detector PRIVATE support)
target_link_libraries(bench_roi_detector PRIVATE otforce::otforce_drivers m)
if(NOT OTF_SANITIZE)  # a sanitizer's slowdown is not the detector's rate
  add_test(NAME bench.roi_detector_runs
           COMMAND ${OTF_EXPECT} 0 "\"work_grab_and_detect_median_ms\": [0-9.]+, .*\"busy\": {.*\"frame_rate_hz\": [0-9.]+"
                   $<TARGET_FILE:bench_roi_detector> --seconds 0.3 --busy 1)
  set_tests_properties(bench.roi_detector_runs PROPERTIES LABELS bench)
endif()
add_custom_target(bench-roi-detector COMMAND bench_roi_detector --seconds 10 --busy 2
                  DEPENDS bench_roi_detector USES_TERMINAL)
# The simulated rig's camera and stage (README, Device drivers: the simulated rig).
add_executable(bench_sim_rig bench/bench_sim_rig.c)
target_include_directories(bench_sim_rig PRIVATE support)
target_link_libraries(bench_sim_rig PRIVATE otforce::otforce_drivers m)
add_test(NAME bench.sim_rig_runs
         COMMAND ${OTF_EXPECT} 0 "\"render_full_frame_384px_median_ms\": [0-9.]+, .*\"realtime_frames_per_s\": [0-9.]+, .*\"stage_readings_per_s\": [0-9.]+"
                 $<TARGET_FILE:bench_sim_rig> --seconds 0.5)
set_tests_properties(bench.sim_rig_runs PROPERTIES LABELS bench)
# The rig session's tick and frame, each beside its part done alone in the same run.
add_executable(bench_session bench/bench_session.c)
target_link_libraries(bench_session PRIVATE otforce::otforce m)
add_test(NAME bench.session_runs COMMAND ${OTF_EXPECT} 0 "\"session_tick_ns\": [0-9]+, \"teleop_tick_ns\": [0-9]+"
                 $<TARGET_FILE:bench_session> 3)
set_tests_properties(bench.session_runs PROPERTIES LABELS bench)

# otf-stage and otf-haptic, on the sim: devices and against otf-emu.
set(STAGE $<TARGET_FILE:otf-stage>)
set(HAPTIC $<TARGET_FILE:otf-haptic>)
set(WITH_EMU sh ${CMAKE_CURRENT_SOURCE_DIR}/tools/with_emu.sh $<TARGET_FILE:otf-emu>)
otf_tool_test(stage_info 0 "\"travel_max_x_um\":80.0,.*\"position_z_um\":40.0" ${STAGE} sim: info --json)
otf_tool_test(stage_move_clamped 0 "\"sent_z_um\":80.0,\"clamped_axes\":4.0.*|clamped axes: z"
              ${STAGE} sim: move 10 20 200 --json)
# The achieved speed is wall-clock distance over duration, so load lowers it (47-48 um/s on
# a quiet machine, less under a parallel ctest): the test asks for 10 to 50, never above.
otf_tool_test(stage_ramp 0 "\"ramps\":\\[\\{\"velocity_um_s\":50.0,\"achieved_um_s\":([1-4][0-9]|50)[.,]"
              ${STAGE} "sim:?slew_um_s=1000" ramp --axis y --velocities 50,100 --distance 4 --json)
otf_tool_test(stage_ramp_csv 0 "^ramp,velocity_um_s,achieved_um_s,duration_s,commands,command_rate_hz"
              ${STAGE} sim: ramp --axis z --velocities 100 --distance 2 --csv)
otf_tool_test(stage_ramp_out_of_travel 3 "leaves the travel"
              ${STAGE} sim: ramp --axis x --velocities 10 --distance 50)
otf_tool_test(stage_ramp_no_axis 2 "ramp needs --axis" ${STAGE} sim: ramp --velocities 1 --distance 1)
otf_tool_test(stage_bad_scheme 3 "unknown stage scheme 'bogus:'" ${STAGE} bogus: info)
otf_tool_test(stage_move_count 2 "move takes 3 numbers" ${STAGE} sim: move 1 2)
otf_tool_test(stage_move_word 2 "takes a number, not 'x'" ${STAGE} sim: move 1 2 x)
otf_tool_test(stage_help 0 "^usage: otf-stage" ${STAGE} --help)
otf_tool_test(stage_version 0 "^otf-stage \\(otforce\\) ${PROJECT_VERSION}$" ${STAGE} --version)
otf_tool_test(stage_list 0 "^\\{\"ports\":\\[" ${STAGE} list --json)
otf_tool_test(stage_list_table 0 "^port +vid:pid +description +looks like" ${STAGE} list)
otf_tool_test(stage_jena_move 0 "\"sent_x_um\":12.5,\"sent_y_um\":30.0,\"sent_z_um\":0.5"
              ${WITH_EMU} jena-nv40 - ${STAGE} jena-nv40://@LINK@ move 12.5 30 0.5 --json)
otf_tool_test(stage_pi_info 0 "\"travel_max_z_um\":100.0,.*\"device\":\\{\"identification\":\"\\(c\\)2015 Physik Instrumente.*\"model\":\"E-727\""
              ${WITH_EMU} pi-gcs "--travel-um 100" ${STAGE} pi-gcs://@LINK@ info --json)
otf_tool_test(stage_jena_unplugged 1 "disconnected"
              ${WITH_EMU} jena-nv40 "--disconnect-after 25" ${STAGE} jena-nv40://@LINK@ ramp --axis x --velocities 100 --distance 5)
otf_tool_test(stage_jena_timeout 1 "no reply within 0.1"
              ${WITH_EMU} jena-nv40 "--latency-ms 300" ${STAGE} jena-nv40://@LINK@ read --timeout-s 0.1)
otf_tool_test(stage_dev_null 1 "/dev/null: not a serial port: it is a character device"
              ${STAGE} jena-nv40:///dev/null info)
# --trace writes a log that replay:FILE then plays back as the controller (a fixture orders them).
set(OTF_STAGE_TRACE ${CMAKE_CURRENT_BINARY_DIR}/stage-info.trace)
otf_tool_test(stage_jena_info_traced 0 "channel0_status +32920 \\(0x8098: closed loop, sensor, remote, actuator ready\\)"
              ${WITH_EMU} jena-nv40 - ${STAGE} jena-nv40://@LINK@ info --trace ${OTF_STAGE_TRACE})
otf_tool_test(stage_replay_info 0 "\"identification\":\"NV403CLE\".*\"version_serno\":\"12345\""
              ${STAGE} replay:${OTF_STAGE_TRACE} info --json)
set_tests_properties(tools.stage_jena_info_traced PROPERTIES FIXTURES_SETUP stage_trace)
set_tests_properties(tools.stage_replay_info PROPERTIES FIXTURES_REQUIRED stage_trace)
otf_tool_test(haptic_info 0 "\"max_force_N\":3.3,\"damping_N_s_per_mm\":0.005"
              ${HAPTIC} sim: info --json)
otf_tool_test(haptic_force 0 "\"sent_x_N\":1.6.*\"sent_y_N\":-1.2"
              ${HAPTIC} "sim:?max_force_N=2" force 4 -3 0 --for-s 0.05 --json)
otf_tool_test(haptic_read_haply 0 "\"position_x_mm\":-?[0-9.e-]+,\"position_y_mm\":[0-9]"
              ${WITH_EMU} haply2diy - ${HAPTIC} haply2diy://@LINK@ read --json)
otf_tool_test(haptic_info_haply 0 "hardware_version +3"
              ${WITH_EMU} haply2diy - ${HAPTIC} haply2diy://@LINK@ info)
otf_tool_test(haptic_force_haply_unplugged 1 "disconnected"
              ${WITH_EMU} haply2diy "--disconnect-after 30" ${HAPTIC} haply2diy://@LINK@ force 0.5 0 0 --for-s 1)
otf_tool_test(haptic_haply_force_cap 3 "max_force_N 1e\\+308 exceeds the device's specified 5 N"
              ${HAPTIC} "haply2diy:///dev/ttyACM0?max_force_N=1e308" info)
otf_tool_test(haptic_no_for 2 "force needs --for-s" ${HAPTIC} sim: force 1 0 0)
otf_tool_test(haptic_bad_scheme 3 "unknown haptic scheme" ${HAPTIC} phantom: info)
otf_tool_test(haptic_help 0 "^usage: otf-haptic" ${HAPTIC} --help)
# sim: URIs follow the URI rules: bad input, exit 3, with a message naming it (issue 18).
otf_tool_test(stage_sim_bogus_key 3 "unknown key 'bogus' for sim:" ${STAGE} "sim:?bogus=1" info)
otf_tool_test(stage_sim_bad_escape 3 "'%' must be followed by two hex digits" ${STAGE} "sim:%ZZ" info)
otf_tool_test(stage_sim_huge_travel 3 "travel_um must be positive and at most 10000 um, not 1e\\+07"
              ${STAGE} "sim:?travel_um=1e7" info)
otf_tool_test(haptic_sim_missing_replay 3 "replay file '/nonexistent/replay.csv': No such file"
              ${HAPTIC} "sim:?replay=/nonexistent/replay.csv" info)
otf_tool_test(haptic_sim_endless_replay 3 "'/dev/zero' is not a regular file" ${HAPTIC} "sim:?replay=/dev/zero" info)
set_tests_properties(tools.haptic_sim_endless_replay PROPERTIES TIMEOUT 5)
otf_tool_test(haptic_sim_operator 0 "\"buttons\":0" ${HAPTIC} "sim:?world=tool&engage=never" read --json)
otf_tool_test(haptic_list 0 "^\\{\"ports\":\\[" ${HAPTIC} list --json)
# otf-detector on the sim: rig, the stand-in libcomedi and the machine's own comedilib.
set(DETECTOR $<TARGET_FILE:otf-detector>)
set(FAKE_COMEDI "lib=$<TARGET_FILE:fake_comedi>")
otf_tool_test(detector_info_comedi 0 "\"channels\":2.0,\"ai0_min_V\":-10.0.*\"ai1_V\":1.250171.*\"driver\":\"comedi_test\""
              ${DETECTOR} "comedi:///dev/comedi0?channels=0,1&${FAKE_COMEDI}" info --json)
otf_tool_test(detector_read_csv 0 "^t_s,x_V,y_V$"
              ${DETECTOR} "comedi:///dev/comedi0?channels=0,1&names=x,y&${FAKE_COMEDI}" read --seconds 0.05 --csv)
otf_tool_test(detector_read_sim 0 "\"samples\":[1-9][0-9]+\.0,.*\"x_sd_V\":0\.00[12]"
              ${DETECTOR} "sim:?world=detector-tool&noise_V=0.0015" read --seconds 0.1 --json)
otf_tool_test(detector_missing_device 3 "cannot open /dev/comedi9: No such file or directory"
              ${DETECTOR} "comedi:///dev/comedi9?${FAKE_COMEDI}" info)
otf_tool_test(detector_duplicate_channel 3 "channels lists channel 1 twice"
              ${DETECTOR} "comedi:///dev/comedi0?channels=1,1&${FAKE_COMEDI}" read)
otf_tool_test(detector_bad_subdevice 3 "subdevice 1 of /dev/comedi0 is an analog output subdevice"
              ${DETECTOR} "comedi:///dev/comedi0?subdevice=1&${FAKE_COMEDI}" info)
otf_tool_test(detector_no_libcomedi 1 "cannot load /nonexistent/libcomedi.so.0"
              ${DETECTOR} "comedi:///dev/comedi0?lib=/nonexistent/libcomedi.so.0" info)
if(NOT OTF_SANITIZE)  # there rendering and detecting a frame takes 20 ms
  otf_tool_test(detector_roi_read 0 "\"undetected\":0\\.0,.*\"detect_ms_median\":0\\.[0-9]+"
                ${DETECTOR} "roi+sim:?world=detector-roi&fps=1000&roi=218,218,64,64&min_rate_hz=100" read --seconds 0.3 --json)
endif()
otf_tool_test(detector_roi_needs_geometry 3 "a camera detector needs the rig's geometry"
              ${DETECTOR} roi+file://${CMAKE_CURRENT_SOURCE_DIR}/data/real/beads_ch3.png info)
otf_tool_test(detector_roi_takes_no_rd 2 "--rd-um-per-V and --zero-V go with a detector in volts"
              ${DETECTOR} "roi+sim:?world=detector-roi&fps=1000&roi=218,218,64,64&min_rate_hz=1" read --seconds 0.1
              --rd-um-per-V 0.5)
otf_tool_test(detector_bad_scheme 3 "unknown detector scheme 'qpd:'" ${DETECTOR} qpd: info)
otf_tool_test(detector_csv_alone 2 "--csv goes with read --seconds" ${DETECTOR} sim: read --csv)
otf_tool_test(detector_help 0 "^usage: otf-detector" ${DETECTOR} --help)
otf_tool_test(detector_version 0 "^otf-detector \\(otforce\\) ${PROJECT_VERSION}$" ${DETECTOR} --version)
otf_tool_test(detector_list 0 "^\\{\"devices\":\\[" ${DETECTOR} list --json)
# comedilib itself (Debian libcomedi0, installed by tools/setup): this machine's kernel has
# no Comedi, so the real library's comedi_open finds no device: bad input, exit 3.
if(EXISTS /usr/lib/libcomedi.so.0 OR EXISTS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libcomedi.so.0)
  otf_tool_test(detector_real_comedilib_no_device 3 "cannot open /dev/comedi-otf-none: No such file or directory \\(comedi_errno 2\\)"
                ${DETECTOR} "comedi:///dev/comedi-otf-none" info)
endif()
# A trace recorded with --csv plays back as the detector (a fixture orders them).
set(OTF_DETECTOR_TRACE ${CMAKE_CURRENT_BINARY_DIR}/detector-trace.csv)
add_test(NAME tools.detector_record
         COMMAND sh -c "\"$1\" \"$2\" read --seconds 0.1 --csv > \"$3\"" sh ${DETECTOR}
                 "comedi:///dev/comedi0?channels=3,4&names=x,y&${FAKE_COMEDI}" ${OTF_DETECTOR_TRACE})
otf_tool_test(detector_replay 0 "\"samples\":[1-9][0-9]+\.0,.*\"x_mean_V\":3\.750209.*\"x_mean_um\":1\.87510"
              ${DETECTOR} "replay:${OTF_DETECTOR_TRACE}?pace=rows" read --seconds 5 --rd-um-per-V 0.5 --json)
set_tests_properties(tools.detector_record PROPERTIES LABELS tools FIXTURES_SETUP detector_trace)
set_tests_properties(tools.detector_replay PROPERTIES FIXTURES_REQUIRED detector_trace)
add_dependencies(otf-detector fake_comedi)

# The drivers benchmark runs end to end (its figures are for reading, not asserting; the
# stall must be found as a timeout).
otf_tool_test(bench_drivers 0 "\"mode\":\"stream thread [^}]*\"targets_superseded\":[0-9]+.*\"haply_stall_detection\":\\{\"timeout_s\":0.3,\"status\":\"the device did not answer in time\""
              $<TARGET_FILE:otf-bench-drivers> $<TARGET_FILE:otf-emu> --seconds 0.2)
otf_tool_test(bench_drivers_detector 0 "\"detector_loop_1khz\":\\[\\{\"device\":\"replay:.*\"device\":\"comedi:.*\"comedi_stall_detection\":\\{\"measured\":true,\"timeout_s\":0.1,\"status\":\"the device stalled the link"
              $<TARGET_FILE:otf-bench-drivers> $<TARGET_FILE:otf-emu> --seconds 0.2 --comedi-lib $<TARGET_FILE:fake_comedi>)
otf_tool_test(bench_drivers_help 0 "^usage: otf-bench-drivers" $<TARGET_FILE:otf-bench-drivers> --help)
otf_tool_test(bench_drivers_version 0 "^otf-bench-drivers \\(otforce\\) ${PROJECT_VERSION}$"
              $<TARGET_FILE:otf-bench-drivers> --version)
otf_tool_test(bench_drivers_usage 2 "--seconds takes a number from 0.05 to 600"
              $<TARGET_FILE:otf-bench-drivers> $<TARGET_FILE:otf-emu> --seconds 0)

# The struct-free tick for LabVIEW, and the shared test vectors (also read by Python and
# Octave below).
otf_check_test(test_guidance_flat unit unit/test_guidance_flat.c)
pkg_check_modules(CJSON REQUIRED IMPORTED_TARGET libcjson)
otf_check_test(test_vectors unit unit/test_vectors.c)
target_link_libraries(test_vectors PRIVATE PkgConfig::CJSON)
target_compile_definitions(test_vectors PRIVATE
  OTF_VECTORS_JSON="${CMAKE_CURRENT_SOURCE_DIR}/data/vectors.json")

# The umbrella header stays loadable by MATLAB's loadlibrary; the self-test shows that each
# rule catches a header that breaks it.
add_test(NAME abi.loadlibrary
         COMMAND ${OTF_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/abi/loadlibrary_lint.py
                 ${CMAKE_C_COMPILER} ${OTF_PUBLIC_INCLUDE} ${OTF_GENERATED_INCLUDE})
add_test(NAME abi.loadlibrary_self_test
         COMMAND ${OTF_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/abi/loadlibrary_lint.py
                 ${CMAKE_C_COMPILER} --self-test)
set_tests_properties(abi.loadlibrary abi.loadlibrary_self_test PROPERTIES LABELS abi)
otf_check_test(test_labview_loop unit unit/test_labview_loop.c)

# The vision benchmark is no ctest test (it takes a minute): `cmake --build --preset default
# --target bench-vision` prints its JSON at SNR 5, 20 and 100, and `--target compare-peers`
# runs trackpy and OpenCV's HoughCircles on the same frames (installing them into a venv).
add_executable(bench_vision bench/bench_vision.c)
target_include_directories(bench_vision PRIVATE support)
target_link_libraries(bench_vision PRIVATE otforce::otforce m)
add_custom_target(bench-vision
  COMMAND bench_vision --snr 5 --frames 10 --repeat 3
  COMMAND bench_vision --snr 20 --frames 10 --repeat 3
  COMMAND bench_vision --snr 100 --frames 10 --repeat 3
  COMMAND bench_vision --snr 20 --frames 10 --repeat 3 --hot-pixels 0.001
  COMMAND bench_vision --snr 20 --frames 10 --repeat 3 --hot-pixels 0.01
  DEPENDS bench_vision USES_TERMINAL)
add_custom_target(bench-vision-models
  COMMAND bench_vision --render
  COMMAND bench_vision --roi
  COMMAND bench_vision --model bright-disc --frames 5
  COMMAND bench_vision --model dark-disc --frames 5
  COMMAND bench_vision --model dark-ring --frames 5
  COMMAND bench_vision --model bright-ring --frames 5
  COMMAND bench_vision --model dome --frames 5
  COMMAND bench_vision --bits 8 --frames 5
  COMMAND bench_vision --crowd 600 --cluster 6 --frames 3
  COMMAND bench_vision --crowd 600 --cluster 6 --frames 3 --bits 8
  COMMAND bench_vision --model bright-disc --frames 5 --refine radial
  COMMAND bench_vision --model dark-disc --frames 5 --refine radial
  COMMAND bench_vision --model dome --frames 5 --refine radial
  COMMAND bench_vision --bits 8 --frames 5 --refine radial
  COMMAND bench_vision --crowd 600 --cluster 6 --frames 3 --refine radial
  DEPENDS bench_vision USES_TERMINAL)
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  # pylake (and tweezepy) on the same traces as otf-calibrate, and their speed; installs
  # them into build/pylake-venv first. Prints the README's tables.
  add_custom_target(compare-pylake
    COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/bench/compare_pylake.py
            --calibrate $<TARGET_FILE:otf-calibrate> --library $<TARGET_FILE:otforce>
            --venv ${PROJECT_SOURCE_DIR}/build/pylake-venv --install --markdown
    DEPENDS otf-calibrate otforce USES_TERMINAL)
  # Real frames from other groups beside their references and trackpy (tests/data/real).
  add_custom_target(compare-real
    COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/bench/compare_real.py
            --vision $<TARGET_FILE:otf-vision> --markdown --venv ${CMAKE_BINARY_DIR}/peers-venv
    DEPENDS otf-vision USES_TERMINAL)
  # The same in the suite, only where the peers' venv exists (it is made by the targets
  # above; CI has none and skips).
  add_test(NAME bench.vision_compare_real
           COMMAND sh -c "[ -x \"$1/bin/python\" ] || exit 77; exec \"$1/bin/python\" \"$2\" --vision \"$3\" --venv \"$1\""
                   sh ${CMAKE_BINARY_DIR}/peers-venv ${CMAKE_CURRENT_SOURCE_DIR}/bench/compare_real.py
                   $<TARGET_FILE:otf-vision>)
  set_tests_properties(bench.vision_compare_real PROPERTIES LABELS peers SKIP_RETURN_CODE 77 TIMEOUT 900)
  add_custom_target(compare-peers
    COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/bench/compare_peers.py
            --bench $<TARGET_FILE:bench_vision> --frames 10 --markdown
            --venv ${CMAKE_BINARY_DIR}/peers-venv
    DEPENDS bench_vision USES_TERMINAL)
endif()

# otf-vision: frames rendered by its own synthetic camera, then detected and tracked.
set(VISION $<TARGET_FILE:otf-vision>)
set(VISION_DATA ${CMAKE_CURRENT_SOURCE_DIR}/tools/data)
set(VISION_WORK ${CMAKE_CURRENT_BINARY_DIR}/vision-work)
file(MAKE_DIRECTORY ${VISION_WORK})
add_test(NAME tools.vision_render
         COMMAND sh -c "\"$1\" render \"$2/scene.json\" -o \"$3/frame.png\" --seed 4 && \"$1\" render \"$2/scene.json\" -o \"$3/frame.tiff\" --seed 5 && \"$1\" render \"$2/scene.json\" -o \"$3/frame8.png\" --seed 6 --8bit && \"$1\" render \"$2/empty.json\" -o \"$3/empty.png\" && \"$1\" render \"$2/glow.json\" -o \"$3/glow.png\" --seed 7"
                 sh ${VISION} ${VISION_DATA} ${VISION_WORK})
set_tests_properties(tools.vision_render PROPERTIES LABELS tools FIXTURES_SETUP vision_frames)
function(otf_vision_test name code pattern)
  otf_tool_test(${name} ${code} ${pattern} ${ARGN})
  set_tests_properties(tools.${name} PROPERTIES FIXTURES_REQUIRED vision_frames)
endfunction()
otf_vision_test(vision_detect_json 0
  "^\\{\"width\":200,\"height\":160,\"pages\":1,\"page\":0,\"spheres\":\\[\\{\"id\":1,\"x_px\":50\\.[23][0-9]*,\"y_px\":60\\.[67][0-9]*,\"r_px\":(8\\.9|9\\.0)[0-9]*,\"x_um\":10\\.0[0-9]*,\"y_um\":12\\.1[0-9]*,\"r_um\":1\\.8[0-9]*,\"kind\":\"mobile\",\"model\":\"bright-disc\",\"intensity\":[0-9.]+,\"sigma_px\":0\\.0[0-9]+,\"sigma_r_px\":0\\.0[0-9]+,\"quality\":0\\.9[0-9]*,\"no_sigma\":false,\"at_edge\":false,\"fitted\":true\\},\\{\"id\":2,\"x_px\":68\\.[23][0-9]*,[^]]*\"kind\":\"anchor\"[^]]*\\},\\{\"id\":3,\"x_px\":140\\.[12][^]]*\\}\\],\"detect_ms\":[0-9.e+-]+,\"warnings\":\\[\\]\\}$"
  ${VISION} detect ${VISION_WORK}/frame.png --json)
otf_vision_test(vision_detect_table 0 "^3 spheres in 200 x 160 px"
  ${VISION} detect ${VISION_WORK}/frame.png)
otf_vision_test(vision_detect_csv 0 "^id,kind,model,x_px,y_px,r_px,x_um,y_um,r_um,intensity,sigma_px,sigma_r_px,quality,flags$"
  ${VISION} detect ${VISION_WORK}/frame.png --csv)
otf_vision_test(vision_detect_csv_row 0 "^3,mobile,bright-disc,140\\.[12][0-9]*,110\\.[01][0-9]*,8\\.[45][0-9]*,28\\.0[0-9]*,22\\.0[0-9]*,1\\.[67][0-9]*,"
  ${VISION} detect ${VISION_WORK}/frame.png --csv)
otf_vision_test(vision_detect_tiff16 0 "\"id\":3,\"x_px\":140\\.[12]"
  ${VISION} detect ${VISION_WORK}/frame.tiff --json)
otf_vision_test(vision_detect_8bit 0 "\"id\":2,\"x_px\":68\\.[23]"
  ${VISION} detect ${VISION_WORK}/frame8.png --json)
otf_vision_test(vision_pixel_size 0 "\"x_um\":5\\.0[0-9]*"
  ${VISION} detect ${VISION_WORK}/frame.png --json --pixel-size-um 0.1)
# Only sphere 2 glows in the fluorescence frame: it is the anchor, the others are mobile.
otf_vision_test(vision_fluorescence 0
  "\"id\":1,[^}]*\"kind\":\"mobile\"[^}]*\},\{\"id\":2,[^}]*\"kind\":\"anchor\"[^}]*\},\{\"id\":3,[^}]*\"kind\":\"mobile\""
  ${VISION} detect ${VISION_WORK}/frame.png --fluorescence ${VISION_WORK}/glow.png --json)
otf_vision_test(vision_fluorescence_size 3 "the fluorescence frame is 64 x 48"
  ${VISION} detect ${VISION_WORK}/frame.png --fluorescence ${VISION_WORK}/empty.png)
otf_vision_test(vision_empty_frame 0 "^\\{\"width\":64,\"height\":48,\"pages\":1,\"page\":0,\"spheres\":\\[\\],\"detect_ms\":[0-9.e+-]+,\"warnings\":\\[\\]\\}$"
  ${VISION} detect ${VISION_WORK}/empty.png --json)
otf_vision_test(vision_track_trapped 0 "^2,3,[a-z]+,140\\.[0-9]+,110\\.[0-9]+,8\\.[0-9]+,1,1$"
  ${VISION} track ${VISION_WORK}/frame.png ${VISION_WORK}/frame.tiff ${VISION_WORK}/frame.png
  --beam-x-px 140 --beam-y-px 110 --csv)
otf_vision_test(vision_track_json 0 "^\\{\"frames\":2,\"width\":200,\"height\":160,\"detect_ms_per_frame\":[0-9.e+-]+,\"tracks\":\\[\\{\"frame\":0,\"id\":1,"
  ${VISION} track ${VISION_WORK}/frame.png ${VISION_WORK}/frame.tiff --json)
add_test(NAME tools.vision_bad_images_and_overlay
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/tools/vision_images.sh ${VISION}
                 ${VISION_WORK}/frame.png ${VISION_WORK}/images)
set_tests_properties(tools.vision_bad_images_and_overlay PROPERTIES LABELS tools
                     FIXTURES_REQUIRED vision_frames)
otf_tool_test(vision_bad_scene_radius 3 "radius_px \\(sphere 0\\) is -1"
  sh -c "printf '{\"width\":10,\"height\":10,\"spheres\":[{\"x_px\":1,\"y_px\":2,\"r_px\":-1}]}' > \"$1/neg.json\" && exec \"$2\" render \"$1/neg.json\" -o \"$1/neg.png\""
  sh ${VISION_WORK} ${VISION})
otf_tool_test(vision_bad_scene_json 3 "not valid JSON"
  sh -c "printf '{\"width\":' > \"$1/cut.json\" && exec \"$2\" render \"$1/cut.json\" -o \"$1/cut.png\""
  sh ${VISION_WORK} ${VISION})
otf_tool_test(vision_bad_scene_kind 3 "kind is 'bead'"
  sh -c "printf '{\"width\":10,\"height\":10,\"spheres\":[{\"x_px\":1,\"y_px\":2,\"r_px\":3,\"kind\":\"bead\"}]}' > \"$1/kind.json\" && exec \"$2\" render \"$1/kind.json\" -o \"$1/kind.png\""
  sh ${VISION_WORK} ${VISION})
otf_tool_test(vision_render_no_output 2 "render needs -o" ${VISION} render ${VISION_DATA}/scene.json)
otf_tool_test(vision_help 0 "^usage: otf-vision" ${VISION} --help)
otf_tool_test(vision_version 0 "^otf-vision \\(otforce\\) ${PROJECT_VERSION}$" ${VISION} --version)
otf_tool_test(vision_no_command 2 "no command given" ${VISION})
otf_tool_test(vision_unknown_command 2 "unknown command 'find'" ${VISION} find x.png)
otf_tool_test(vision_unknown_option 2 "unknown option '--radius'" ${VISION} detect x.png --radius 3)
otf_tool_test(vision_two_formats 2 "choose --json or --csv" ${VISION} detect x.png --json --csv)
otf_tool_test(vision_half_beam 2 "give both --beam-x-px and --beam-y-px" ${VISION} track x.png --beam-x-px 3)
# Real frames from other groups (tests/data/real/README.md) against their references.
add_test(NAME tools.vision_real_frames
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/tools/vision_real.sh ${VISION}
                 ${CMAKE_CURRENT_SOURCE_DIR}/data/real ${VISION_WORK}/real)
set_tests_properties(tools.vision_real_frames PROPERTIES LABELS tools)
# Stacks (issue 17): detect reads one page and says so; track reads every page.
set(STACKS ${CMAKE_CURRENT_SOURCE_DIR}/data/stacks)
otf_tool_test(vision_stack_warns 0 "warning: '[^']*bead_3pages.tif' has 3 pages. detect read page 0"
  ${VISION} detect ${STACKS}/bead_3pages.tif)
otf_tool_test(vision_stack_page 0 "\"pages\":3,\"page\":2,\"spheres\":\\[\\{\"id\":1,\"x_px\":32\\.[12]"
  ${VISION} detect ${STACKS}/bead_3pages.tif --page 2 --json)
otf_tool_test(vision_stack_track 0 "^0,1,unknown,30\\.[12][0-9]*,.*\n1,1,unknown,31\\.[12][0-9]*,.*\n2,1,unknown,32\\.[12]"
  ${VISION} track ${STACKS}/bead_3pages.tif --csv)
otf_tool_test(vision_stack_track_json 0 "^\\{\"frames\":3,"
  ${VISION} track ${STACKS}/bead_3pages.tif --json --min-radius-px 6 --max-radius-px 12 --contrast bright)
otf_tool_test(vision_page_not_whole 2 "--page takes a whole number" ${VISION} detect ${STACKS}/bead_3pages.tif --page 1.5)
# Contrast and the models, on the synthetic camera's frames: a dark disc, both rings, a dome.
foreach(model dark-disc dark-ring bright-ring dome)
  add_test(NAME tools.vision_model_${model}
           COMMAND sh -c "printf '{\"width\": 96, \"height\": 80, \"background_e\": 4000, \"model\": \"%s\", \"spheres\": [{\"x_px\": 40.3, \"y_px\": 38.6, \"r_px\": 12}]}' \"$3\" > \"$2/$3.json\" && \"$1\" render \"$2/$3.json\" -o \"$2/$3.png\" --snr 30 > /dev/null && \"$1\" detect \"$2/$3.png\" --json | grep -Eq \"x_px.:40\\.[234][0-9]*,.y_px.:38\\.[567][0-9]*,.r_px.:1[12]\\.[0-9]*,[^}]*.model.:.$3\""
           sh ${VISION} ${VISION_WORK} ${model})
  set_tests_properties(tools.vision_model_${model} PROPERTIES LABELS tools)
endforeach()
otf_tool_test(vision_contrast_forced 0 "^0 spheres"
  sh -c "\"$1\" detect \"$2/dark-disc.png\" --contrast bright" sh ${VISION} ${VISION_WORK})
set_tests_properties(tools.vision_contrast_forced PROPERTIES DEPENDS tools.vision_model_dark-disc)
otf_tool_test(vision_bad_contrast 2 "--contrast takes auto, bright, dark or ring" ${VISION} detect x.png --contrast pale)
otf_tool_test(vision_bad_refine 2 "--refine takes profile or radial, not 'fast'" ${VISION} detect x.png --refine fast)
otf_tool_test(vision_track_bad_refine 2 "--refine takes profile or radial, not .pale." ${VISION} track x.png --refine pale)
# Without a fit, the stack's bead where the fit finds it (30.2, 31.2, 32.2 px), flagged
# unfitted in the JSON.
otf_tool_test(vision_stack_track_radial 0 "^0,1,unknown,30\\.[12][0-9]*,.*\n1,1,unknown,31\\.[12][0-9]*,.*\n2,1,unknown,32\\.[12]"
  ${VISION} track ${STACKS}/bead_3pages.tif --csv --refine radial)
otf_tool_test(vision_detect_radial_flagged 0 "\"x_px\":32\\.[12][0-9]*,.*\"fitted\":false"
  ${VISION} detect ${STACKS}/bead_3pages.tif --page 2 --json --refine radial)
otf_tool_test(vision_bad_threshold 2 "--threshold takes a pixel value of 0 or more" ${VISION} detect x.png --threshold -1)
otf_tool_test(vision_render_jpeg_16bit 2 "cannot hold 16-bit pixels" ${VISION} render ${VISION_DATA}/scene.json -o ${VISION_WORK}/x.jpg)
otf_tool_test(vision_render_jpeg_8bit 0 "x8\\.jpg: 200 x 160 px, 3 spheres, bright-disc, SNR 20, seed 1, 8 bit"
  ${VISION} render ${VISION_DATA}/scene.json -o ${VISION_WORK}/x8.jpg --8bit)
otf_tool_test(vision_render_bad_model 2 "--model takes bright-disc" ${VISION} render ${VISION_DATA}/scene.json -o ${VISION_WORK}/m.png --model flat)

# otf-teleop, the main job, headless on the simulated rig; and otf-sim's experiments.
set(TELEOP $<TARGET_FILE:otf-teleop>)
set(OTF_TEST_PYTHON ${Python3_EXECUTABLE})
# Under a sanitizer the simulated camera is too slow for the session ever to engage.
if(OTF_SANITIZE)
  set(OTF_SLOW_CAMERA 1)
else()
  set(OTF_SLOW_CAMERA 0)
endif()
add_test(NAME tools.teleop_session
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/tools/teleop_session.sh ${TELEOP} ${OTF_TEST_PYTHON}
                 ${CMAKE_CURRENT_BINARY_DIR}/teleop-session ${OTF_SLOW_CAMERA} --duration-s 15)
add_test(NAME tools.teleop_visual_only
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/tools/teleop_session.sh ${TELEOP} ${OTF_TEST_PYTHON}
                 ${CMAKE_CURRENT_BINARY_DIR}/teleop-visual ${OTF_SLOW_CAMERA} --duration-s 15 --condition V --seed 2)
add_test(NAME tools.teleop_sigterm
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/tools/teleop_signal.sh ${TELEOP} ${OTF_TEST_PYTHON}
                 ${CMAKE_CURRENT_BINARY_DIR}/teleop-sigterm TERM 143
                 ${CMAKE_CURRENT_SOURCE_DIR}/data/teleop_steer.json)
add_test(NAME tools.teleop_sigint
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/tools/teleop_signal.sh ${TELEOP} ${OTF_TEST_PYTHON}
                 ${CMAKE_CURRENT_BINARY_DIR}/teleop-sigint INT 130
                 ${CMAKE_CURRENT_SOURCE_DIR}/data/teleop_steer.json)
set_tests_properties(tools.teleop_session tools.teleop_visual_only tools.teleop_sigterm tools.teleop_sigint
                     PROPERTIES LABELS tools)
# The stage is sent commands only while the session moves it, so the emulated stage's
# disconnect shows only in a session that engages: not in a sanitizer build (above).
if(NOT OTF_SANITIZE)
  add_test(NAME tools.teleop_stage_fault
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/tools/teleop_stage_fault.sh ${TELEOP} $<TARGET_FILE:otf-emu>
                   ${OTF_TEST_PYTHON} ${CMAKE_CURRENT_BINARY_DIR}/teleop-stage-fault)
  set_tests_properties(tools.teleop_stage_fault PROPERTIES LABELS tools)
endif()
otf_tool_test(teleop_help 0 "^usage: otf-teleop" ${TELEOP} --help)
otf_tool_test(teleop_bad_condition 2 "--condition takes V\\+H or V" ${TELEOP} --condition H)
otf_tool_test(teleop_bad_feedback 2 "--feedback takes guidance, trap or both" ${TELEOP} --feedback force)
otf_tool_test(teleop_negative_feedback_gain 2 "--feedback-gain takes a gain from 0" ${TELEOP} --feedback both --feedback-gain -1)
otf_tool_test(teleop_nan_feedback_gain 2 "--feedback-gain" ${TELEOP} --feedback both --feedback-gain nan)
# The bead's offset from a position detector: a recorded trace replayed row by row (a real
# detector needs its Rd, and a real rig the trap's calibration); the detector options only
# with trap feedback.
if(NOT OTF_SANITIZE)  # there the simulated camera is too slow for the session to engage
  otf_tool_test(teleop_trap_feedback_replay 0 "\"bead_offsets\": 301,"
                ${TELEOP} --seed 1 --duration-s 2 --feedback trap --json --no-realtime
                --detector replay:${CMAKE_CURRENT_SOURCE_DIR}/data/detector_trace_sim.csv?pace=rows --rd-um-per-v 0.5)
endif()
# The camera's region of interest around the beam, 64 x 64 px at 1000 frames/s, as the
# detector (roi+CAMERA, the session's geometry); its frames without the bead are reported.
# min_rate_hz 100: a loaded CI machine must not refuse the rate at open.
if(NOT OTF_SANITIZE)
  otf_tool_test(teleop_trap_feedback_roi 0 "\"roi_frames_undetected\": 0"
                ${TELEOP} --seed 1 --duration-s 2 --feedback both --json --no-realtime
                --detector roi+sim:?world=default&fps=1000&roi=218,218,64,64&min_rate_hz=100)
endif()
otf_tool_test(teleop_roi_takes_no_rd 2 "--rd-um-per-v goes with a detector in volts"
              ${TELEOP} --feedback trap --rd-um-per-v 0.5
              --detector roi+sim:?world=default&fps=1000&roi=218,218,64,64&min_rate_hz=1)
otf_tool_test(teleop_detector_needs_rd 2 "--rd-um-per-v RX,RY\\[,RZ\\] is needed with a real detector"
              ${TELEOP} --feedback trap --detector replay:${CMAKE_CURRENT_SOURCE_DIR}/data/detector_trace_sim.csv)
otf_tool_test(teleop_detector_rd_per_channel 2 "--rd-um-per-v takes one value or one per detector channel \\(2\\)"
              ${TELEOP} --feedback trap --detector replay:${CMAKE_CURRENT_SOURCE_DIR}/data/detector_trace_sim.csv
              --rd-um-per-v 0.5,0.5,0.5,0.5)
otf_tool_test(teleop_detector_without_feedback 2 "go with --feedback trap\\|both" ${TELEOP} --detector sim:)
otf_tool_test(teleop_detector_missing 3 "detector trace '/nonexistent.csv'"
              ${TELEOP} --feedback trap --detector replay:/nonexistent.csv --rd-um-per-v 0.5)
otf_tool_test(teleop_bad_stage 3 "unknown stage scheme" ${TELEOP} --stage bogus:)
otf_tool_test(teleop_missing_task 3 "cannot open" ${TELEOP} --task ${CMAKE_CURRENT_SOURCE_DIR}/data/nonexistent.json)
otf_tool_test(teleop_bad_task 3 "missing \"anchor_id\"" ${TELEOP} --task ${CMAKE_CURRENT_SOURCE_DIR}/data/bad/task_no_anchor.json)
# Outputs and inputs are checked before the session starts, and inputs are bounded.
otf_tool_test(teleop_view_not_png 2 "--view writes a PNG" ${TELEOP} --view ${CMAKE_CURRENT_BINARY_DIR}/view.jpg)
otf_tool_test(teleop_video_not_avi 2 "--video writes Motion JPEG" ${TELEOP} --video ${CMAKE_CURRENT_BINARY_DIR}/view.mp4)
otf_tool_test(teleop_log_no_folder 3 "cannot write the trial log: No such file or directory"
              ${TELEOP} --log ${CMAKE_CURRENT_BINARY_DIR}/no-such-folder/trial.csv)
otf_tool_test(teleop_snapshots_no_folder 3 "not a writable directory"
              ${TELEOP} --snapshots ${CMAKE_CURRENT_BINARY_DIR}/no-such-folder)
otf_tool_test(teleop_task_endless 3 "larger than 64 KiB" ${TELEOP} --task /dev/zero)
otf_tool_test(teleop_goal_outside_travel 3 "is 1000 um. the stage.s travel can take the sphere only to"
              ${TELEOP} --json --task ${CMAKE_CURRENT_SOURCE_DIR}/data/bad/task_far_goal.json)
set_tests_properties(tools.teleop_view_not_png tools.teleop_video_not_avi tools.teleop_log_no_folder
                     tools.teleop_snapshots_no_folder tools.teleop_task_endless PROPERTIES TIMEOUT 5)
set(SIM $<TARGET_FILE:otf-sim>)
otf_tool_test(sim_experiment1 0 "\"conditions\":\\{\"V\":\\{\"completion_time_s\":\\{\"mean\":[0-9.e+-]+,\"sd\":[0-9.e+-]+,\"count\":3\\}.*\"V\\+H\":\\{\"completion_time_s\""
              ${SIM} experiment1 --trials 3 --json --plot ${CMAKE_CURRENT_BINARY_DIR}/experiment1.png)
otf_tool_test(sim_experiment2 0 "\"V\\+H\":\\{\"success_rate\":\\{\"mean\":[0-9.]+"
              ${SIM} experiment2 --trials 3 --json)
otf_tool_test(sim_experiment3 0 "\"V\\+H\\+F\":\\{\"completion_time_s\":\\{\"mean\":[0-9.e+-]+.*\"escapes\":\\{\"mean\":[0-9.e+-]+"
              ${SIM} experiment3 --trials 1 --json)
# Strict JSON: a measure no trial gave (one trial of Experiment II binds few spheres) is
# null with its count and a warning, never nan.
foreach(experiment experiment1 experiment2 experiment3)
  add_test(NAME tools.sim_json_${experiment}
           COMMAND ${OTF_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/sim_json.py ${SIM} ${experiment} --trials 1)
  set_tests_properties(tools.sim_json_${experiment} PROPERTIES LABELS tools)
endforeach()
# The tools' number reader against strtod, bit for bit.
add_executable(test_parse_decimal tools/test_parse_decimal.cpp)
target_link_libraries(test_parse_decimal PRIVATE otf_cli PkgConfig::CHECK Threads::Threads m)
target_include_directories(test_parse_decimal PRIVATE support)
add_test(NAME tools.test_parse_decimal COMMAND test_parse_decimal)
set_tests_properties(tools.test_parse_decimal PROPERTIES LABELS tools)
# Experiment III's measures against the specimen as it is (tools/sim/experiments.hpp).
add_executable(test_sim_experiments tools/test_sim_experiments.cpp)
target_link_libraries(test_sim_experiments PRIVATE otf_sim PkgConfig::CHECK Threads::Threads m)
target_include_directories(test_sim_experiments PRIVATE support)
add_test(NAME tools.test_sim_experiments COMMAND test_sim_experiments)
set_tests_properties(tools.test_sim_experiments PROPERTIES LABELS tools TIMEOUT 600)
if(NOT OTF_SANITIZE)  # two whole trials: minutes under a sanitizer, and only the tool's sums are checked
  add_test(NAME tools.sim_contacts
           COMMAND ${OTF_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/sim_contacts.py ${SIM}
                   ${PROJECT_SOURCE_DIR}/tools/otf-sim/contacts.py ${CMAKE_CURRENT_BINARY_DIR}/experiment3-trace.csv)
  set_tests_properties(tools.sim_contacts PROPERTIES LABELS tools)
endif()
otf_tool_test(sim_trace_not_three 2 "--trace is for experiment3" ${SIM} experiment1 --trace /dev/null)
otf_tool_test(sim_trace_unwritable 3 "cannot write the trace" ${SIM} experiment3 --trace /nonexistent/trace.csv)
otf_tool_test(sim_table 0 "binding: max angular deviation" ${SIM} experiment1 --trials 2)
otf_tool_test(sim_bad_trials 2 "--trials takes a whole number" ${SIM} experiment1 --trials 0)
otf_tool_test(sim_unknown 2 "unknown command 'experiment4'" ${SIM} experiment4)

# otf-calibrate run: a whole escape calibration on the simulated rig (trap model, stage,
# camera and vision), against the simulated trap's truth: 10 pN/um, 3.3 pN. The run is the
# same for a seed (a manual-clock world). The fit takes the drag where the world holds the
# bead, 20 R above the glass: 6 pi eta R times Faxen's 1.0289, 0.033994 pN s/um (in bulk,
# 0.033039, it read the stiffness 2.9 % low: 9.79 for seed 14). Escapes fall on 5 um/s
# steps, and with 3 ramps most seeds put all three in one leg, where the escape fit has no
# spread to fit and does not converge: seeds 1-4, 6-9 and 11-13 do; 5, 10 and 14 spread
# them (seed 14: 3.17 pN, 10.08 +- 0.13 pN/um; 9.8 to 10.3 is within 2 standard errors).
otf_tool_test(calibrate_run 0 "\"escape_force_pN\": 3\\.[0-4][0-9]*.*\"stiffness_pN_per_um\": (9\\.[89]|10\\.[0-2])[0-9]*,.*\"drag_pN_s_per_um\": 0\\.03399[0-9]*,"
              ${CALIBRATE} run --radius-um 1.75 --temperature-c 20 --height-um 1.925 --ramps 3 --seed 14 --json
              --csv ${CMAKE_CURRENT_BINARY_DIR}/run-ramps.csv)
otf_tool_test(calibrate_run_real_rig 2 "drives the simulated rig"
              ${CALIBRATE} run --stage jena-nv40:///dev/null --radius-um 1.75 --temperature-c 20 --height-um 1.925)
otf_tool_test(calibrate_run_bad_ramps 2 "--ramps takes a whole number"
              ${CALIBRATE} run --radius-um 1.75 --temperature-c 20 --height-um 1.925 --ramps 0)
otf_tool_test(calibrate_run_needs_radius 2 "run needs --radius-um" ${CALIBRATE} run --temperature-c 20)
# otf-calibrate run-active: an active calibration on the simulated rig against its trap's
# 10 pN/um. Seed 3 over 20 s gives 9.5 +- 1.8 pN/um; 7 to 13 is about 1.7 standard
# errors. Before the exact Ornstein-Uhlenbeck step, the exposure-averaged camera and the
# fitted noise floor, 40 s gave 24 +- 2.
otf_tool_test(calibrate_run_active 0 "\"stiffness_pN_per_um\": ([7-9]|1[0-2])\\.[0-9]*.*\"noise_floor_um2_per_hz\": "
              ${CALIBRATE} run-active --radius-um 1.75 --temperature-c 20 --seconds 20 --seed 3 --json)
otf_tool_test(calibrate_run_active_real_rig 2 "run-active drives the simulated rig"
              ${CALIBRATE} run-active --stage jena-nv40:///dev/null --radius-um 1.75 --temperature-c 20)
otf_tool_test(calibrate_run_active_too_fast 2 "an amplitude of at most 0\\.995 um"
              ${CALIBRATE} run-active --radius-um 1.75 --temperature-c 20 --drive-amplitude-um 2)

# Every bad input of tests/data/bad/cases.tsv gets its exit code and message, and nothing
# on stdout.
add_test(NAME tools.bad_inputs
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/tools/bad_inputs.sh ${CMAKE_CURRENT_SOURCE_DIR}/tools/expect.sh
                 ${CMAKE_CURRENT_SOURCE_DIR}/data/bad ${CMAKE_CURRENT_BINARY_DIR}/bad-inputs
                 $<TARGET_FILE:otf-learn> $<TARGET_FILE:otf-calibrate> $<TARGET_FILE:otf-teleop>
                 $<TARGET_FILE:otf-vision> $<TARGET_FILE:otf-stage>)
set_tests_properties(tools.bad_inputs PROPERTIES LABELS tools TIMEOUT 300)

# --- ThreadSanitizer: the threaded tests -------------------------------------------------
# Label threads: every test whose code runs on more than one thread. threads.test_threads
# makes the calls otforce documents as thread-safe at once, from the threads of a rig (stage
# stream, OpenHaptics servo, Haply link, opencv camera worker, scene readers and writer,
# messages, the teleoperation loop); the others are the stage stream's and the devices'
# own tests (the detector's I/O thread among them), thread-local and per-handle errors, the session with its haptic, camera and
# control threads at once, the drivers benchmark's stream against
# otf-emu and a whole otf-teleop session. The tsan preset builds the target `threads` and
# runs them with tests/tsan.supp; `ctest -L threads` runs them in any build.
add_custom_target(threads)
function(otf_threads_tests)
  cmake_parse_arguments(PARSE_ARGV 0 arg "" "" "TESTS;TARGETS")
  set_property(TEST ${arg_TESTS} APPEND PROPERTY LABELS threads)
  add_dependencies(threads ${arg_TARGETS})
endfunction()
otf_driver_test(test_threads threads/test_threads.c threads)
target_compile_definitions(test_threads PRIVATE FAKE_HD_PATH="$<TARGET_FILE:fake_hd>")
target_link_libraries(test_threads PRIVATE ${CMAKE_DL_LIBS})
add_dependencies(test_threads fake_hd)
add_dependencies(threads test_threads)
otf_threads_tests(
  TESTS drivers.test_stage_sim drivers.test_haptic drivers.test_camera unit.test_errors
        unit.test_session unit.test_session_threads tools.bench_drivers tools.teleop_session
  TARGETS test_stage_sim test_haptic test_camera test_errors test_session test_session_threads
          otf-bench-drivers otf-teleop)
# The detector's I/O thread against the stand-in libcomedi, and its 1 kHz benchmark; the
# camera ROI detector's thread against the simulated rig's 1 kHz camera.
otf_threads_tests(TESTS drivers.test_detector tools.bench_drivers_detector drivers.test_roi_detector
                  TARGETS test_detector fake_comedi test_roi_detector)

# The suppressions hide only third-party reports: each mode of tsan_racy first triggers
# them, then commits a race or a lock-order inversion of ours, which must still fail. The
# first test shows that the suppression is still needed (a stale one fails it); the serial
# mode, that OpenCV's loops stay on the calling thread (tests/threads/opencv_serial.cpp).
if(OTF_TSAN)
  add_executable(tsan_racy threads/tsan_racy.cpp)
  target_include_directories(tsan_racy SYSTEM PRIVATE ${OTF_OPENCV_INCLUDE})
  target_link_libraries(tsan_racy PRIVATE otforce::otforce Threads::Threads
                        ${OTF_OPENCV_IMGCODECS} ${OTF_OPENCV_CORE})
  add_dependencies(threads tsan_racy)
  set(OTF_TSAN_EXPECT ${CMAKE_COMMAND} -E env
      "TSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/tsan.supp:print_suppressions=1"
      sh ${CMAKE_CURRENT_SOURCE_DIR}/threads/tsan_expect.sh)
  set(OTF_TSAN_MATCHED "^ *[0-9]+ deadlock:CPLCreateOrAcquireMutexEx$")
  add_test(NAME threads.tsan_gdal_inversion_unsuppressed
           COMMAND ${CMAKE_COMMAND} -E env "TSAN_OPTIONS=second_deadlock_stack=1"
                   sh ${CMAKE_CURRENT_SOURCE_DIR}/threads/tsan_expect.sh 66
                   "WARNING: ThreadSanitizer: lock-order-inversion" "CPLCreateOrAcquireMutexEx"
                   -- $<TARGET_FILE:tsan_racy> codecs)
  add_test(NAME threads.tsan_gdal_inversion_suppressed
           COMMAND ${OTF_TSAN_EXPECT} 0 "${OTF_TSAN_MATCHED}" "!WARNING: ThreadSanitizer"
                   -- $<TARGET_FILE:tsan_racy> codecs)
  add_test(NAME threads.tsan_reports_a_race_in_libotforce
           COMMAND ${OTF_TSAN_EXPECT} 66 "WARNING: ThreadSanitizer: data race"
                   "#[0-9]+ otf_governor_step " "${OTF_TSAN_MATCHED}"
                   -- $<TARGET_FILE:tsan_racy> handle)
  add_test(NAME threads.tsan_reports_a_race_under_parallel_for
           COMMAND ${OTF_TSAN_EXPECT} 66 "WARNING: ThreadSanitizer: data race"
                   "add_to_the_shared_count" "${OTF_TSAN_MATCHED}"
                   -- $<TARGET_FILE:tsan_racy> parallel)
  add_test(NAME threads.tsan_opencv_runs_on_the_caller
           COMMAND ${OTF_TSAN_EXPECT} 0 "!WARNING: ThreadSanitizer" -- $<TARGET_FILE:tsan_racy> serial)
  add_test(NAME threads.tsan_reports_our_lock_order_inversion
           COMMAND ${OTF_TSAN_EXPECT} 66 "WARNING: ThreadSanitizer: lock-order-inversion"
                   "take_second_then_first" "${OTF_TSAN_MATCHED}"
                   -- $<TARGET_FILE:tsan_racy> locks)
  set_tests_properties(threads.tsan_gdal_inversion_unsuppressed threads.tsan_gdal_inversion_suppressed
                       threads.tsan_reports_a_race_in_libotforce
                       threads.tsan_reports_a_race_under_parallel_for
                       threads.tsan_opencv_runs_on_the_caller
                       threads.tsan_reports_our_lock_order_inversion PROPERTIES LABELS threads)
endif()
