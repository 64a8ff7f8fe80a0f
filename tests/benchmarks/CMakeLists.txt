# Google Benchmark programs: speed is measured here and reported in notes,
# never asserted in tests. Not run by ctest.
file(GLOB ACTIVECAL_BENCHMARKS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_benchmark.cc)
foreach(bench_source ${ACTIVECAL_BENCHMARKS})
  get_filename_component(bench ${bench_source} NAME_WE)
  add_executable(${bench} ${bench_source})
  target_link_libraries(${bench} PRIVATE activecal::estimation benchmark::benchmark benchmark::benchmark_main)
  target_include_directories(${bench} PRIVATE ${PROJECT_SOURCE_DIR})
  set_target_properties(${bench} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endforeach()
