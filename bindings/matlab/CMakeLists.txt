# The MEX gateway, built with Octave's mkoctfile --mex against this build's libotforce
# (MATLAB users build the same file with build_mex.m), and the Octave tests.

# Installed as source: the +otforce package, the gateway and build_mex.m, which builds the
# MEX against the installed tree in MATLAB or Octave (README, Bindings).
set(OTF_MATLAB_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/otforce/matlab)
install(DIRECTORY +otforce DESTINATION ${OTF_MATLAB_INSTALL_DIR})
install(FILES otforce_mex.c build_mex.m DESTINATION ${OTF_MATLAB_INSTALL_DIR})
find_program(OTF_MKOCTFILE mkoctfile)
find_program(OTF_OCTAVE octave-cli)
if(NOT OTF_MKOCTFILE OR NOT OTF_OCTAVE)
  message(WARNING "mkoctfile or octave-cli not found: the MATLAB/Octave binding is not built "
                  "(tools/setup installs octave and liboctave-dev); its test will fail")
  if(BUILD_TESTING)
    add_test(NAME matlab.octave COMMAND sh -c "echo 'octave-cli/mkoctfile missing: run tools/setup' >&2; exit 1")
    set_tests_properties(matlab.octave PROPERTIES LABELS matlab)
  endif()
  return()
endif()

set(OTF_MEX ${CMAKE_CURRENT_BINARY_DIR}/otforce_mex.mex)
set(OTF_MEX_SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/otforce_mex.c)
add_custom_command(
  OUTPUT ${OTF_MEX}
  COMMAND ${CMAKE_COMMAND} -E env "CFLAGS=-std=c99 -Wall -Wextra -pedantic -Werror -O2"
          ${OTF_MKOCTFILE} --mex -I${OTF_PUBLIC_INCLUDE} -I${OTF_GENERATED_INCLUDE}
          -I${PROJECT_SOURCE_DIR}/drivers/include
          -L$<TARGET_FILE_DIR:otforce_drivers> -lotforce_drivers
          -L$<TARGET_FILE_DIR:otforce> -lotforce -Wl,-rpath,$<TARGET_FILE_DIR:otforce>
          -Wl,-rpath,$<TARGET_FILE_DIR:otforce_drivers>
          -o ${OTF_MEX} ${OTF_MEX_SOURCE}
  DEPENDS ${OTF_MEX_SOURCE} otforce otforce_drivers
  COMMENT "Building the Octave MEX gateway otforce_mex.mex"
  VERBATIM)
add_custom_target(otforce_mex ALL DEPENDS ${OTF_MEX})

if(BUILD_TESTING)
  set(OTF_OCTAVE_CODE "addpath('${CMAKE_CURRENT_BINARY_DIR}'), addpath('${CMAKE_CURRENT_SOURCE_DIR}'), addpath('${CMAKE_CURRENT_SOURCE_DIR}/tests'), run_tests('${PROJECT_SOURCE_DIR}/tests/data/vectors.json')")
  add_test(NAME matlab.octave
           COMMAND ${OTF_OCTAVE} --no-gui --quiet --no-init-file --no-window-system
                   --eval ${OTF_OCTAVE_CODE})
  set_tests_properties(matlab.octave PROPERTIES LABELS matlab
                       ENVIRONMENT "${OTF_BINDING_ENV}"
                       PASS_REGULAR_EXPRESSION "15 of 15 tests passed")
  # The README's commands: install, build the MEX against the installed tree with
  # build_mex.m, and run the README's snippet with it.
  add_test(NAME matlab.installed
           COMMAND sh ${PROJECT_SOURCE_DIR}/tests/install/matlab.sh ${PROJECT_BINARY_DIR}
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/installed-work ${OTF_OCTAVE})
  set_tests_properties(matlab.installed PROPERTIES LABELS "matlab;install"
                       ENVIRONMENT "${OTF_BINDING_ENV}")
endif()
