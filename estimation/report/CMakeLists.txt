# activecal::report - the calibration report (report.h: the page, report.md,
# figures, overlays, the 3-D scene), the plots through gnuplot (plot.h) and
# the child processes that run it (child_process.h). Usable from the public
# API and from Python as from activecal_calibrate; interrupts reach it as a
# stop predicate (ReportInput::should_stop), never as signals.
add_library(activecal_report
  child_process.cc
  plot.cc
  report.cc
  report_figures.cc
  report_html.cc
  report_model.cc
  report_overlay.cc
  report_scene.cc)
add_library(activecal::report ALIAS activecal_report)
target_link_libraries(activecal_report PUBLIC activecal::refine activecal::detection PRIVATE opencv_imgproc)
