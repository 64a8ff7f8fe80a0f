# libFuzzer targets (clang only): configure a separate tree with
#   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DACTIVECAL_FUZZ=ON
# and run e.g. build-fuzz/fuzz/dataset_reader_fuzzer tests/fuzz/corpus/dataset_reader
# (scripts/fuzz.sh does this for a bounded time for every target; .ci/run
# calls it when clang is present).
function(activecal_fuzzer fuzzer)
  add_executable(${fuzzer} ${fuzzer}.cc)
  target_link_libraries(${fuzzer} PRIVATE ${ARGN})
  target_include_directories(${fuzzer} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(${fuzzer} PRIVATE -fsanitize=fuzzer)
  target_link_options(${fuzzer} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${fuzzer} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
endfunction()

activecal_fuzzer(dataset_reader_fuzzer activecal::dataset)
activecal_fuzzer(solvers_fuzzer activecal::closed_form)
activecal_fuzzer(scenario_reader_fuzzer activecal::simulation)
activecal_fuzzer(flag_file_fuzzer activecal_app_common)
activecal_fuzzer(image_header_fuzzer activecal::detection opencv_core)
activecal_fuzzer(importer_fuzzer activecal::detection opencv_core opencv_imgcodecs)
activecal_fuzzer(detection_cache_fuzzer activecal::detection opencv_core opencv_imgcodecs)
activecal_fuzzer(pose_file_fuzzer activecal::detection opencv_core)
activecal_fuzzer(api_arrays_fuzzer activecal::activecal)
activecal_fuzzer(bag_reader_fuzzer activecal::recording)
