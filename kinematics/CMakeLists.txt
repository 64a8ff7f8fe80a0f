# activecal::kinematics - DH arm, mobile base and the frame chain (paper section 3).
file(GLOB ACTIVECAL_KINEMATICS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(activecal_kinematics ${ACTIVECAL_KINEMATICS_SOURCES})
add_library(activecal::kinematics ALIAS activecal_kinematics)
target_include_directories(activecal_kinematics PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(activecal_kinematics PUBLIC activecal::geometry)
