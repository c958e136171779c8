# Documentation: the C API reference (Doxygen, from the public headers), the Python API
# reference (pydoc, from the docstrings), the tools' man pages (help2man, from --help) and
# the MATLAB/Octave package. `cmake --build build/default --target docs` builds the two
# references into build/default/docs/; the man pages are built with the tools and installed
# under share/man/man1.
if(SKBUILD)
  return()  # the wheel carries the Python package only
endif()

# --- API reference -----------------------------------------------------------------------
find_program(OTF_DOXYGEN doxygen)
find_program(OTF_DOXYGEN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(OTF_DOXYGEN_PYTHON python3)
set(OTF_API_DOCS_DIR ${CMAKE_CURRENT_BINARY_DIR}/api)
configure_file(Doxyfile.in ${CMAKE_CURRENT_BINARY_DIR}/Doxyfile @ONLY)
if(OTF_DOXYGEN)
  file(MAKE_DIRECTORY ${OTF_API_DOCS_DIR})
  # Warnings are errors (WARN_AS_ERROR): an undocumented declaration fails the build.
  set(OTF_DOXYGEN_COMMAND sh -c "\"$1\" \"$2\" || (cat \"$3\" >&2 && exit 1)"
      sh ${OTF_DOXYGEN} ${CMAKE_CURRENT_BINARY_DIR}/Doxyfile ${OTF_API_DOCS_DIR}/warnings.log)
  add_custom_target(docs-api
    COMMAND ${OTF_DOXYGEN_COMMAND}
    COMMENT "API reference: ${OTF_API_DOCS_DIR}/html/index.html"
    VERBATIM)
  if(BUILD_TESTING)
    add_test(NAME docs.api COMMAND ${OTF_DOXYGEN_COMMAND})
    set_tests_properties(docs.api PROPERTIES LABELS docs)
  endif()
else()
  add_custom_target(docs-api
    COMMAND ${CMAKE_COMMAND} -E echo "doxygen not found: run tools/setup" COMMAND false)
endif()
add_custom_target(docs DEPENDS docs-api)

# --- Python API reference: pydoc's HTML, one page per module ----------------------------
# (Not in the sanitizer builds: their library cannot be loaded into Python without the
# sanitizer runtime, and their documentation is the same.)
if(OTF_BUILD_BINDINGS AND NOT OTF_SANITIZE)
  set(OTF_PYTHON_DOCS_DIR ${CMAKE_CURRENT_BINARY_DIR}/python)
  file(MAKE_DIRECTORY ${OTF_PYTHON_DOCS_DIR})
  file(GLOB OTF_PYTHON_MODULES RELATIVE ${PROJECT_SOURCE_DIR}/bindings/python/otforce
       CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/bindings/python/otforce/[a-z]*.py)
  set(OTF_PYDOC_NAMES otforce)
  foreach(module IN LISTS OTF_PYTHON_MODULES)
    string(REGEX REPLACE "\\.py$" "" module ${module})
    list(APPEND OTF_PYDOC_NAMES otforce.${module})
  endforeach()
  add_custom_target(docs-python
    COMMAND ${CMAKE_COMMAND} -E env "PYTHONPATH=${PROJECT_SOURCE_DIR}/bindings/python"
            "OTFORCE_LIBRARY=$<TARGET_FILE:otforce>"
            "OTFORCE_DRIVERS_LIBRARY=$<TARGET_FILE:otforce_drivers>" PYTHONDONTWRITEBYTECODE=1
            ${OTF_DOXYGEN_PYTHON} -m pydoc -w ${OTF_PYDOC_NAMES}
    WORKING_DIRECTORY ${OTF_PYTHON_DOCS_DIR}
    DEPENDS otforce otforce_drivers
    COMMENT "Python API reference: ${OTF_PYTHON_DOCS_DIR}/otforce.html"
    VERBATIM)
  add_dependencies(docs docs-python)
  if(BUILD_TESTING)
    # The pages are written, and carry the docstrings (a result field's unit, for one).
    add_test(NAME docs.python
             COMMAND sh -c "cmake --build \"$1\" --target docs-python > \"$2/build.log\" 2>&1 || (cat \"$2/build.log\" && exit 1) && grep -q 'escape_force_pN:&nbsp;escape&nbsp;force' \"$2/otforce.calibration.html\""
                     sh ${PROJECT_BINARY_DIR} ${OTF_PYTHON_DOCS_DIR})
    set_tests_properties(docs.python PROPERTIES LABELS docs)
  endif()
endif()

# --- man pages ---------------------------------------------------------------------------
# One line per tool for the NAME section (a man page's whatis entry).
set(OTF_MAN_NAME_otf-teleop "teleoperate a haptic optical-tweezers rig, real or simulated")
set(OTF_MAN_NAME_otf-sim "the paper's Experiments I and II with a simulated operator")
set(OTF_MAN_NAME_otf-calibrate "optical-trap physics and calibration: viscosity, wall factors, escape ramps, power spectra")
set(OTF_MAN_NAME_otf-learn "fit a learning curve y = a exp(-b x) + c to trial data")
set(OTF_MAN_NAME_otf-vision "detect, classify, track and render microspheres in camera frames")
set(OTF_MAN_NAME_otf-stage "drive an XYZ piezo stage by device URI")
set(OTF_MAN_NAME_otf-haptic "read and drive a haptic device by device URI")
set(OTF_MAN_NAME_otf-detector "read a position detector (quadrant photodiode, DAQ card) by device URI")
set(OTF_MAN_NAME_otf-emu "pseudo-terminal emulators of the stage and haptic-device protocols")

get_property(OTF_INSTALLED_TOOLS GLOBAL PROPERTY OTF_INSTALLED_TOOLS)
if(OTF_INSTALLED_TOOLS)
  find_program(OTF_HELP2MAN help2man)
  if(NOT OTF_HELP2MAN)
    message(FATAL_ERROR "help2man not found: run tools/setup (or configure with OTF_BUILD_TOOLS=OFF)")
  endif()
  set(OTF_MAN_DIR ${CMAKE_CURRENT_BINARY_DIR}/man1)
  file(MAKE_DIRECTORY ${OTF_MAN_DIR})
  set(OTF_MAN_PAGES)
  foreach(tool IN LISTS OTF_INSTALLED_TOOLS)
    if(NOT DEFINED OTF_MAN_NAME_${tool})
      message(FATAL_ERROR "docs/CMakeLists.txt: give ${tool} its man page's one-line NAME (OTF_MAN_NAME_${tool})")
    endif()
    set(page ${OTF_MAN_DIR}/${tool}.1)
    add_custom_command(OUTPUT ${page}
      COMMAND ${OTF_HELP2MAN} --no-info --no-discard-stderr --section 1
              --source "otforce ${PROJECT_VERSION}" --manual "otforce manual"
              --name ${OTF_MAN_NAME_${tool}}
              --include ${CMAKE_CURRENT_SOURCE_DIR}/man-see-also.h2m
              --output ${page} $<TARGET_FILE:${tool}>
      DEPENDS ${tool} ${CMAKE_CURRENT_SOURCE_DIR}/man-see-also.h2m
      COMMENT "man page ${tool}.1"
      VERBATIM)
    list(APPEND OTF_MAN_PAGES ${page})
  endforeach()
  add_custom_target(man ALL DEPENDS ${OTF_MAN_PAGES})
  install(FILES ${OTF_MAN_PAGES} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
endif()
