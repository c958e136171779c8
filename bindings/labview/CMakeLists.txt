# The LabVIEW-safe subset: subset.txt against the headers (libotforce's and the drivers')
# and the rules, README.md's table in step with it, and a self-test that the checker
# refuses what breaks a rule.
if(NOT BUILD_TESTING)
  return()
endif()
set(OTF_LV ${OTF_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/labview_subset.py)
set(OTF_LV_ARGS ${OTF_PUBLIC_INCLUDE} ${OTF_GENERATED_INCLUDE} ${PROJECT_SOURCE_DIR}/drivers/include
    ${CMAKE_CURRENT_SOURCE_DIR}/subset.txt)
add_test(NAME labview.subset COMMAND ${OTF_LV} check ${OTF_LV_ARGS} ${CMAKE_CURRENT_SOURCE_DIR}/README.md)
add_test(NAME labview.subset_self_test COMMAND ${OTF_LV} self-test ${OTF_LV_ARGS})
set_tests_properties(labview.subset labview.subset_self_test PROPERTIES LABELS "labview;abi")
