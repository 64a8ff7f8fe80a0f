# activecal::geometry - poses, the camera model, lines and conics.
# Depends on Eigen only (plus OpenCV core for camera-matrix conversion).
file(GLOB ACTIVECAL_GEOMETRY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(activecal_geometry ${ACTIVECAL_GEOMETRY_SOURCES})
add_library(activecal::geometry ALIAS activecal_geometry)
target_include_directories(activecal_geometry PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(activecal_geometry PUBLIC Eigen3::Eigen opencv_core glog::glog)
