# tests/ mirrors the source tree: one GoogleTest executable per code folder,
# built from every *_test.cc in it. tests/apps holds end-to-end tests that run
# the built programs.
include(GoogleTest)
foreach(suite geometry kinematics estimation apps)
  file(GLOB suite_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${suite}/*_test.cc)
  if(suite_sources)
    add_executable(${suite}_tests ${suite_sources})
    target_link_libraries(${suite}_tests PRIVATE activecal::estimation GTest::gtest GTest::gtest_main)
    target_include_directories(${suite}_tests PRIVATE ${PROJECT_SOURCE_DIR})
    target_compile_definitions(${suite}_tests PRIVATE
      ACTIVECAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      ACTIVECAL_BINARY_DIR="${PROJECT_BINARY_DIR}")
    gtest_discover_tests(${suite}_tests DISCOVERY_TIMEOUT 60
      PROPERTIES ENVIRONMENT "ACTIVECAL_BIN=${PROJECT_BINARY_DIR}/bin")
  endif()
endforeach()
