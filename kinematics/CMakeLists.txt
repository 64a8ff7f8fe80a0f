# activecal::kinematics - DH arm, URDF chains, mobile base and the frame chain
# (paper section 3). URDF files are parsed with urdfdom (liburdfdom-dev).
add_library(activecal_kinematics
  dh_arm.cc
  frame_chain.cc
  urdf_chain.cc)
add_library(activecal::kinematics ALIAS activecal_kinematics)
target_include_directories(activecal_kinematics PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(activecal_kinematics PUBLIC activecal::geometry
  PRIVATE urdfdom::urdfdom_model console_bridge::console_bridge)
