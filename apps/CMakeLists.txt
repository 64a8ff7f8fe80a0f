# Every apps/activecal_<name>.cc is one program; apps/common/ is the shared
# command-line plumbing (flags to options, exit codes, interrupts, progress,
# plots, the report) linked into each.
add_library(activecal_app_common STATIC
  common/app.cc
  common/convention_advice.cc
  common/interrupt.cc
  common/options_flags.cc
  common/plot.cc
  common/progress.cc
  common/report.cc
  common/run_info.cc)
target_include_directories(activecal_app_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(activecal_app_common PUBLIC activecal::experiments activecal::detection gflags glog::glog
  PRIVATE opencv_imgproc opencv_imgcodecs)
# The source revision at configure time, recorded in run.yaml files.
execute_process(COMMAND git rev-parse HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE ACTIVECAL_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET RESULT_VARIABLE git_result)
if(NOT git_result EQUAL 0 OR NOT ACTIVECAL_GIT_REVISION)
  set(ACTIVECAL_GIT_REVISION "unknown")
endif()
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/common/run_info.cc PROPERTIES
  COMPILE_DEFINITIONS ACTIVECAL_GIT_REVISION="${ACTIVECAL_GIT_REVISION}")

foreach(app activecal_calibrate activecal_check activecal_experiment activecal_import activecal_plan
        activecal_simulate)
  add_executable(${app} ${app}.cc)
  target_link_libraries(${app} PRIVATE activecal_app_common)
  set_target_properties(${app} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endforeach()
