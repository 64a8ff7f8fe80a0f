# Every apps/activecal_<name>.cc is one program; apps/common/ is the shared
# command-line plumbing (flag parsing, flags to options, exit codes,
# interrupts, the output transaction, progress) linked into each; the report
# and the plots are estimation/report's.
add_library(activecal_app_common STATIC
  common/app.cc
  common/convention_advice.cc
  common/interrupt.cc
  common/output_transaction.cc
  common/progress.cc
  common/run_info.cc
  common/user_stderr.cc)
target_include_directories(activecal_app_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(activecal_app_common PUBLIC activecal::activecal gflags glog::glog)
# The source revision of the build (apps/common/git_revision.cmake, run at
# every build), for --version and run.yaml.
add_custom_target(activecal_git_revision
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/git_revision.h
          -P ${CMAKE_CURRENT_SOURCE_DIR}/common/git_revision.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/git_revision.h
  COMMENT "Recording the source revision")
add_dependencies(activecal_app_common activecal_git_revision)
target_include_directories(activecal_app_common PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/common/run_info.cc PROPERTIES
  COMPILE_DEFINITIONS ACTIVECAL_VERSION="${PROJECT_VERSION}"
  OBJECT_DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/git_revision.h)

foreach(app activecal_calibrate activecal_check activecal_experiment activecal_import activecal_plan
        activecal_simulate)
  add_executable(${app} ${app}.cc)
  target_link_libraries(${app} PRIVATE activecal_app_common)
  if(app STREQUAL activecal_import)
    target_link_libraries(${app} PRIVATE activecal::recording)
  endif()
  set_target_properties(${app} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  install(TARGETS ${app} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
endforeach()
