# Command-line tools. They use libotforce only through its public C API, like any lab's code.
add_library(otf_cli STATIC cli/cli.cpp cli/progress.cpp)
target_include_directories(otf_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(otf_cli PUBLIC otforce::otforce)

add_executable(otf-calibrate otf-calibrate/main.cpp)
target_link_libraries(otf-calibrate PRIVATE otf_cli)

# otf-vision reads and writes images with OpenCV's imgcodecs (and videos with videoio) and
# JSON with nlohmann-json; the library's vision API does the rest.
find_package(nlohmann_json 3 REQUIRED)
find_library(OTF_OPENCV_IMGCODECS opencv_imgcodecs REQUIRED)
find_library(OTF_OPENCV_VIDEOIO opencv_videoio REQUIRED)
add_executable(otf-vision otf-vision/main.cpp)
target_include_directories(otf-vision SYSTEM PRIVATE ${OTF_OPENCV_INCLUDE})
target_link_libraries(otf-vision PRIVATE otf_cli nlohmann_json::nlohmann_json
  ${OTF_OPENCV_VIDEOIO} ${OTF_OPENCV_IMGCODECS} ${OTF_OPENCV_IMGPROC} ${OTF_OPENCV_CORE})

install(TARGETS otf-calibrate otf-vision RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
