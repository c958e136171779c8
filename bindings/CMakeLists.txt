# The language bindings: Python (pure, over the C ABI), MATLAB/Octave (one MEX gateway) and
# the LabVIEW subset. Their tests run the built library from the build tree.
set(OTF_PUBLIC_INCLUDE ${PROJECT_SOURCE_DIR}/libotforce/include)
set(OTF_GENERATED_INCLUDE ${PROJECT_BINARY_DIR}/libotforce/include)

# Interpreters load the library with dlopen; under the sanitizers the sanitizer's runtime
# (ASan's, or TSan's) must be loaded first, and the interpreters' own exit-time allocations
# are not ours to report.
# libstdc++ is preloaded too: ASan's __cxa_throw interceptor binds to it at start-up, and
# python3 does not link it (otherwise every exception thrown in libotforce aborts).
set(OTF_BINDING_ENV "OTFORCE_LIBRARY=$<TARGET_FILE:otforce>"
    "OTFORCE_DRIVERS_LIBRARY=$<TARGET_FILE:otforce_drivers>")
if(OTF_SANITIZE)
  if(OTF_TSAN)
    set(OTF_SANITIZER_RUNTIME libtsan.so)
  else()
    set(OTF_SANITIZER_RUNTIME libasan.so)
  endif()
  execute_process(COMMAND ${CMAKE_C_COMPILER} -print-file-name=${OTF_SANITIZER_RUNTIME}
                  OUTPUT_VARIABLE OTF_SANITIZER_LIBRARY OUTPUT_STRIP_TRAILING_WHITESPACE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so
                  OUTPUT_VARIABLE OTF_LIBSTDCXX OUTPUT_STRIP_TRAILING_WHITESPACE)
  list(APPEND OTF_BINDING_ENV "LD_PRELOAD=${OTF_SANITIZER_LIBRARY}:${OTF_LIBSTDCXX}"
       "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()

# The system python3 first: tools/setup installs numpy and pytest as Debian packages.
find_program(OTF_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(OTF_PYTHON python3)

add_subdirectory(python)
add_subdirectory(matlab)
add_subdirectory(labview)
