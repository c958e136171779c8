# pytest under ctest, against the library in this build tree.
if(NOT BUILD_TESTING)
  return()
endif()
set(OTF_PYTEST_ENV ${OTF_BINDING_ENV}
    "PYTHONPATH=${CMAKE_CURRENT_SOURCE_DIR}"
    "OTFORCE_INCLUDE=${OTF_PUBLIC_INCLUDE}"
    "OTFORCE_GENERATED_INCLUDE=${OTF_GENERATED_INCLUDE}"
    "PYTHONDONTWRITEBYTECODE=1")
add_test(NAME python.pytest
         COMMAND ${OTF_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
add_test(NAME python.example
         COMMAND ${OTF_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/examples/force_map.py
                 --output ${CMAKE_CURRENT_BINARY_DIR}/force_map.png)
set_tests_properties(python.pytest python.example PROPERTIES
                     LABELS python ENVIRONMENT "${OTF_PYTEST_ENV}")
