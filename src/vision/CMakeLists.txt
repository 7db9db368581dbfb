# Vision: landmark extraction from grey images on OpenCV 4 (core, imgproc), and the image files
# (PNG) on libpng. Debian packs OpenCV without OpenCVConfig.cmake, so the pieces are found by hand.
# Not imgcodecs: loading it costs every start of the CLI about 0.1 s (docs/performance.md).
find_path(OMNILOC_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4)
find_library(OMNILOC_OPENCV_CORE opencv_core)
find_library(OMNILOC_OPENCV_IMGPROC opencv_imgproc)
foreach(piece OMNILOC_OPENCV_INCLUDE_DIR OMNILOC_OPENCV_CORE OMNILOC_OPENCV_IMGPROC)
  if(NOT ${piece})
    message(FATAL_ERROR "OpenCV not found (${piece}). Install the Debian packages "
                        "libopencv-core-dev libopencv-imgproc-dev "
                        "(scripts/setup.sh does).")
  endif()
endforeach()

add_library(omniloc_opencv INTERFACE)
# SYSTEM: OpenCV's own headers are not -Wconversion clean.
target_include_directories(omniloc_opencv SYSTEM INTERFACE ${OMNILOC_OPENCV_INCLUDE_DIR})
target_link_libraries(omniloc_opencv INTERFACE ${OMNILOC_OPENCV_IMGPROC} ${OMNILOC_OPENCV_CORE})
find_package(PNG REQUIRED GLOBAL)  # GLOBAL: the vision tests write odd PNGs with it too

add_library(omniloc_vision
  extraction_config.cpp
  landmark_blobs.cpp
  stereo_matching.cpp
  stereo_extraction.cpp
  pattern_extraction.cpp
  image_files.cpp
)
add_library(omniloc::vision ALIAS omniloc_vision)
# io for InputError and the atomic file writer; OpenCV stays private to the library (no OpenCV
# type crosses its headers).
target_link_libraries(omniloc_vision PUBLIC omniloc_core omniloc_io
                                     PRIVATE omniloc_opencv PNG::PNG omniloc_warnings)
