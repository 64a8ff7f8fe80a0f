# libFuzzer targets (clang only): configure a separate tree with
#   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DACTIVECAL_FUZZ=ON
# and run e.g. build-fuzz/fuzz/dataset_reader_fuzzer tests/fuzz/corpus/dataset_reader
# (.ci/run does this for a bounded time when clang is present).
file(GLOB ACTIVECAL_FUZZERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzzer.cc)
foreach(fuzz_source ${ACTIVECAL_FUZZERS})
  get_filename_component(fuzzer ${fuzz_source} NAME_WE)
  add_executable(${fuzzer} ${fuzz_source})
  target_link_libraries(${fuzzer} PRIVATE activecal::estimation)
  target_include_directories(${fuzzer} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(${fuzzer} PRIVATE -fsanitize=fuzzer)
  target_link_options(${fuzzer} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${fuzzer} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
endforeach()
