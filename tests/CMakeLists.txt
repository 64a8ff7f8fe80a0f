# tests/ mirrors the source tree: one GoogleTest executable per library,
# built from every *_test.cc in its folder and linking only that library and
# the lower layers its tests use as fixtures (the simulator's scenes, the
# detectors' importers). tests/apps holds end-to-end tests that run the built
# programs. tests/layout checks that no file includes a folder above its own.
include(GoogleTest)

function(activecal_test_suite name folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cc)
  add_executable(${name}_tests ${sources})
  target_link_libraries(${name}_tests PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
  target_include_directories(${name}_tests PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name}_tests PRIVATE
    ACTIVECAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ACTIVECAL_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name}_tests DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "ACTIVECAL_BIN=${PROJECT_BINARY_DIR}/bin")
endfunction()

activecal_test_suite(geometry geometry activecal::geometry opencv_calib3d)
# orocos-kdl (liborocos-kdl-dev) cross-checks the URDF chains' forward kinematics.
find_package(orocos_kdl REQUIRED)
activecal_test_suite(kinematics kinematics activecal::kinematics urdfdom::urdfdom_model ${orocos_kdl_LIBRARIES})
target_include_directories(kinematics_tests SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
activecal_test_suite(io estimation/io activecal::io)
activecal_test_suite(dataset estimation/dataset activecal::dataset)
activecal_test_suite(closed_form estimation/closed_form activecal::closed_form opencv_calib3d opencv_imgproc)
activecal_test_suite(simulation estimation/simulation activecal::simulation)
activecal_test_suite(detection estimation/detection activecal::detection activecal::simulation
  opencv_aruco opencv_calib3d opencv_imgproc opencv_imgcodecs)
activecal_test_suite(recording estimation/recording activecal::recording)
activecal_test_suite(refine estimation/refine activecal::refine activecal::simulation activecal::detection
  urdfdom::urdfdom_model
  opencv_calib3d)
activecal_test_suite(planning estimation/planning activecal::planning)
activecal_test_suite(experiments estimation/experiments activecal::experiments)
# The public API from arrays (activecal/activecal.h).
activecal_test_suite(api activecal activecal::activecal)
# tests/apps also replays the fuzzers' corpora (tests/fuzz counts as the
# apps layer), so it links the programs' common library too.
activecal_test_suite(apps apps activecal::simulation activecal_app_common opencv_imgcodecs opencv_imgproc
  opencv_aruco activecal::recording activecal_ros1)

# The Python module through Debian's python3-pytest: the package as built
# (build/python), the programs beside it for the comparisons.
if(ACTIVECAL_PYTHON_FOUND)
  add_test(NAME Python.Module
    COMMAND ${ACTIVECAL_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(Python.Module PROPERTIES ENVIRONMENT
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python;ACTIVECAL_BIN=${PROJECT_BINARY_DIR}/bin;ACTIVECAL_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()

# The layer rule over the whole tree, and the check itself on a planted
# upward include.
add_test(NAME Layout.NoUpwardIncludes
  COMMAND ${CMAKE_COMMAND} -DACTIVECAL_ROOT=${PROJECT_SOURCE_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/layout/check_includes.cmake)
# The input guard is the one way in (tests/layout/check_opens.cmake), and
# the check itself on a planted raw ifstream.
add_test(NAME Layout.OnlyTheGuardOpensFiles
  COMMAND ${CMAKE_COMMAND} -DACTIVECAL_ROOT=${PROJECT_SOURCE_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/layout/check_opens.cmake)
add_test(NAME Layout.OpensCheckRefusesAPlantedIfstream
  COMMAND ${CMAKE_COMMAND} -DACTIVECAL_SOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/layout/planted_open_test.cmake)
add_test(NAME Layout.CheckRefusesAPlantedUpwardInclude
  COMMAND ${CMAKE_COMMAND} -DACTIVECAL_SOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/layout/planted_include_test.cmake)
