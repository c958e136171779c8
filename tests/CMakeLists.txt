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
otf_check_test(test_vision unit unit/test_vision.c)
otf_check_test(test_tracker unit unit/test_tracker.c)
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
  DEPENDS bench_vision USES_TERMINAL)
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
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
  "^\\{\"width\":200,\"height\":160,\"spheres\":\\[\\{\"id\":1,\"x_px\":50\\.[23][0-9]*,\"y_px\":60\\.[67][0-9]*,\"r_px\":(8\\.9|9\\.0)[0-9]*,\"x_um\":10\\.0[0-9]*,\"y_um\":12\\.1[0-9]*,\"r_um\":1\\.8[0-9]*,\"kind\":\"mobile\",\"intensity\":[0-9.]+,\"sigma_px\":0\\.0[0-9]+\\},\\{\"id\":2,\"x_px\":68\\.[23][0-9]*,[^]]*\"kind\":\"anchor\"[^]]*\\},\\{\"id\":3,\"x_px\":140\\.[12][^]]*\\}\\]\\}$"
  ${VISION} detect ${VISION_WORK}/frame.png --json)
otf_vision_test(vision_detect_table 0 "^3 spheres in 200 x 160 px"
  ${VISION} detect ${VISION_WORK}/frame.png)
otf_vision_test(vision_detect_csv 0 "^id,kind,x_px,y_px,r_px,x_um,y_um,r_um,intensity,sigma_px\n?.*"
  ${VISION} detect ${VISION_WORK}/frame.png --csv)
otf_vision_test(vision_detect_csv_row 0 "^3,mobile,140\\.[12][0-9]*,110\\.[01][0-9]*,8\\.[45][0-9]*,28\\.0[0-9]*,22\\.0[0-9]*,1\\.[67][0-9]*,"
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
otf_vision_test(vision_empty_frame 0 "^\\{\"width\":64,\"height\":48,\"spheres\":\\[\\]\\}$"
  ${VISION} detect ${VISION_WORK}/empty.png --json)
otf_vision_test(vision_track_trapped 0 "^2,3,[a-z]+,140\\.[0-9]+,110\\.[0-9]+,8\\.[0-9]+,1,1$"
  ${VISION} track ${VISION_WORK}/frame.png ${VISION_WORK}/frame.tiff ${VISION_WORK}/frame.png
  --beam-x-px 140 --beam-y-px 110 --csv)
otf_vision_test(vision_track_json 0 "^\\{\"frames\":2,\"tracks\":\\[\\{\"frame\":0,\"id\":1,"
  ${VISION} track ${VISION_WORK}/frame.png ${VISION_WORK}/frame.tiff --json)
add_test(NAME tools.vision_bad_images_and_overlay
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/tools/vision_images.sh ${VISION}
                 ${VISION_WORK}/frame.png ${VISION_WORK}/images)
set_tests_properties(tools.vision_bad_images_and_overlay PROPERTIES LABELS tools
                     FIXTURES_REQUIRED vision_frames)
otf_tool_test(vision_bad_scene_radius 3 "radius_px \\(sphere 0\\) is -1"
  sh -c "printf '{\"width\":10,\"height\":10,\"spheres\":[{\"x_px\":1,\"y_px\":2,\"r_px\":-1}]}' > \"$1/neg.json\" && exec \"$2\" render \"$1/neg.json\" -o \"$1/neg.png\""
  sh ${VISION_WORK} ${VISION})
otf_tool_test(vision_bad_scene_json 3 "is not valid JSON"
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
