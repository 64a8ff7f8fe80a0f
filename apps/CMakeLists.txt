# Every apps/activecal_<name>.cc is one program; apps/common/*.cc is shared
# command-line plumbing (flag handling, exit codes) linked into each.
file(GLOB ACTIVECAL_APP_COMMON CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/common/*.cc)
add_library(activecal_app_common STATIC ${ACTIVECAL_APP_COMMON})
target_include_directories(activecal_app_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(activecal_app_common PUBLIC activecal::estimation gflags glog::glog)
# The source revision at configure time, recorded in run.yaml files.
execute_process(COMMAND git rev-parse HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE ACTIVECAL_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET RESULT_VARIABLE git_result)
if(NOT git_result EQUAL 0 OR NOT ACTIVECAL_GIT_REVISION)
  set(ACTIVECAL_GIT_REVISION "unknown")
endif()
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/common/run_info.cc PROPERTIES
  COMPILE_DEFINITIONS ACTIVECAL_GIT_REVISION="${ACTIVECAL_GIT_REVISION}")

file(GLOB ACTIVECAL_APPS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/activecal_*.cc)
foreach(app_source ${ACTIVECAL_APPS})
  get_filename_component(app ${app_source} NAME_WE)
  add_executable(${app} ${app_source})
  target_link_libraries(${app} PRIVATE activecal_app_common)
  set_target_properties(${app} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endforeach()
