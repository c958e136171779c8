# pytest under ctest, against the library in this build tree.
if(NOT BUILD_TESTING)
  return()
endif()
set(OTF_PYTEST_ENV ${OTF_BINDING_ENV}
    "PYTHONPATH=${CMAKE_CURRENT_SOURCE_DIR}"
    "OTFORCE_INCLUDE=${OTF_PUBLIC_INCLUDE}"
    "OTFORCE_GENERATED_INCLUDE=${OTF_GENERATED_INCLUDE}"
    "OTFORCE_DRIVERS_INCLUDE=${PROJECT_SOURCE_DIR}/drivers/include"
    "OTFORCE_TEST_FAKE_COMEDI=$<TARGET_FILE:fake_comedi>"
    "PYTHONDONTWRITEBYTECODE=1")
add_test(NAME python.pytest
         COMMAND ${OTF_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
add_test(NAME python.example
         COMMAND ${OTF_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/examples/force_map.py
                 --output ${CMAKE_CURRENT_BINARY_DIR}/force_map.png)
add_test(NAME python.example_calibrate
         COMMAND ${OTF_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/examples/calibrate.py
                 --output ${CMAKE_CURRENT_BINARY_DIR}/spectrum.png)
set_tests_properties(python.pytest python.example python.example_calibrate PROPERTIES
                     LABELS python ENVIRONMENT "${OTF_PYTEST_ENV}")

# pip builds the wheel (scikit-build-core: CMake on this repository, the libraries bundled),
# installs it into a fresh venv and runs it with env -i. Its CMake build lies next to this
# build directory, at its depth, so that ccache serves the objects built here; the
# sanitizer presets leave it to the default one.
if(NOT OTF_SANITIZE)
  add_test(NAME install.python
           COMMAND sh ${PROJECT_SOURCE_DIR}/tests/install/python.sh ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/wheel-work ${PROJECT_BINARY_DIR}-wheel ${OTF_PYTHON}
                   ${CMAKE_C_COMPILER} ${CMAKE_CXX_COMPILER} "${CMAKE_CXX_COMPILER_LAUNCHER}")
  set_tests_properties(install.python PROPERTIES LABELS install SKIP_RETURN_CODE 77 TIMEOUT 900)
endif()
