# pytest under ctest, against the library in this build tree.
if(NOT BUILD_TESTING)
  return()
endif()
set(OTF_PYTEST_ENV ${OTF_BINDING_ENV}
    "PYTHONPATH=${CMAKE_CURRENT_SOURCE_DIR}"
    "OTFORCE_INCLUDE=${OTF_PUBLIC_INCLUDE}"
    "OTFORCE_GENERATED_INCLUDE=${OTF_GENERATED_INCLUDE}"
    "OTFORCE_DRIVERS_INCLUDE=${PROJECT_SOURCE_DIR}/drivers/include"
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

# pip install into a fresh venv, against the library installed in a scratch prefix.
list(FILTER OTF_BINDING_ENV EXCLUDE REGEX "^OTFORCE_(DRIVERS_)?LIBRARY=")
add_test(NAME install.python
         COMMAND sh ${PROJECT_SOURCE_DIR}/tests/install/python.sh ${PROJECT_BINARY_DIR}
                 ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/install-work ${OTF_PYTHON})
set_tests_properties(install.python PROPERTIES LABELS install ENVIRONMENT "${OTF_BINDING_ENV}")
