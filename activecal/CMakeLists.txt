# activecal::activecal - the public API (activecal.h: datasets from arrays
# or folders, the calibration with every sigma and the verdict, the result
# and report written) and the job it shares with activecal_calibrate
# (calibrate_job.h), the program's flags as options (calibrate_settings.h,
# options_flags.h). The layer above estimation/: it may use every library
# there; apps/ and python/ use it.
add_library(activecal_api
  activecal.cc
  calibrate_job.cc
  calibrate_settings.cc
  import_settings.cc
  options_flags.cc)
add_library(activecal::activecal ALIAS activecal_api)
set_target_properties(activecal_api PROPERTIES EXPORT_NAME activecal OUTPUT_NAME activecal)
target_link_libraries(activecal_api PUBLIC activecal::experiments activecal::report activecal::detection)
set_source_files_properties(activecal.cc PROPERTIES COMPILE_DEFINITIONS ACTIVECAL_VERSION="${PROJECT_VERSION}")
