# activecal::detection - features from images: the standard targets through
# OpenCV, the IRL-2001 detector, sub-pixel edges, image datasets and the
# importers of public real image sets.
add_library(activecal_detection
  folder_import.cc
  grey_image.cc
  image_detection.cc
  image_file.cc
  irl_detector.cc
  real_import.cc
  subpixel_edges.cc
  targets.cc)
add_library(activecal::detection ALIAS activecal_detection)
target_link_libraries(activecal_detection PUBLIC activecal::dataset opencv_core
  PRIVATE opencv_imgproc opencv_calib3d opencv_aruco)
