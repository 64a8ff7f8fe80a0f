# activecal::geometry - poses, the camera model, lines and conics.
# Depends on Eigen only (plus OpenCV core for camera-matrix conversion).
add_library(activecal_geometry
  camera.cc
  conic.cc
  conic_fit.cc
  lines.cc
  rigid3.cc)
add_library(activecal::geometry ALIAS activecal_geometry)
target_include_directories(activecal_geometry PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/activecal>)
target_link_libraries(activecal_geometry PUBLIC Eigen3::Eigen opencv_core glog::glog)
