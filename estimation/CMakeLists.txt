# activecal::estimation - the dataset model, simulator, closed forms, RANSAC,
# Ceres problems and costs, covariance.
file(GLOB ACTIVECAL_ESTIMATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(activecal_estimation ${ACTIVECAL_ESTIMATION_SOURCES})
add_library(activecal::estimation ALIAS activecal_estimation)
target_include_directories(activecal_estimation PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(activecal_estimation PUBLIC
  activecal::geometry activecal::kinematics Ceres::ceres yaml-cpp
  opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d opencv_aruco)
