cmake_minimum_required(VERSION 3.16)
project(activecal VERSION 0.1.0 LANGUAGES CXX)

# activecal: pose determination and joint calibration of a mobile-task robot
# (Jin, Park and Lee, "Pose Determination of a Mobile-Task Robot Using an
# Active Calibration of the Landmark").

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The libraries are static and installed (a CMake package, pkg-config); they
# are also linked into the Python module, a shared object, hence PIC.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ACTIVECAL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ACTIVECAL_BUILD_TESTS "Build the GoogleTest suite" ON)
option(ACTIVECAL_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(ACTIVECAL_FUZZ "Build the libFuzzer targets in tests/fuzz (needs clang)" OFF)
# The Python module (python/): on when pybind11 and numpy are found, off in
# the sanitized and fuzzing trees (an instrumented extension needs the
# sanitizer runtime preloaded into python3).
option(ACTIVECAL_PYTHON "Build the Python module (pybind11-dev, python3-numpy)" ON)

include(GNUInstallDirs)

add_compile_options(-Wall -Wextra)
if(ACTIVECAL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# The fuzz targets are guided by the coverage of the code they reach, so
# every library is instrumented for it (the runtime links into the fuzzers
# only).
if(ACTIVECAL_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d aruco)
find_package(yaml-cpp REQUIRED)
find_package(gflags REQUIRED)
find_package(glog REQUIRED)
find_package(urdfdom REQUIRED)  # robot.urdf (kinematics/urdf_chain.h)
find_package(console_bridge REQUIRED)

# The layer rule (tests/layout/check_includes.cmake): a file that includes a
# folder above its own stops the configuration, naming the include.
include(tests/layout/check_includes.cmake)
activecal_check_includes(${PROJECT_SOURCE_DIR} activecal_layer_problems)
if(activecal_layer_problems)
  string(REPLACE ";" "\n  " activecal_layer_text "${activecal_layer_problems}")
  message(FATAL_ERROR "layer rule broken:\n  ${activecal_layer_text}")
endif()

# Each code folder is one library target (estimation/ holds one per concern).
add_subdirectory(geometry)
add_subdirectory(kinematics)
add_subdirectory(estimation)
add_subdirectory(activecal)
add_subdirectory(apps)
if(ACTIVECAL_PYTHON AND NOT ACTIVECAL_SANITIZE AND NOT ACTIVECAL_FUZZ)
  add_subdirectory(python)
endif()

if(ACTIVECAL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(ACTIVECAL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "ACTIVECAL_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++)")
  endif()
  add_subdirectory(tests/fuzz)
endif()

if(ACTIVECAL_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(tests/benchmarks)
endif()

# The install (cmake --install build --prefix P): the static libraries and
# their public headers (under include/activecal/, with activecal/activecal.h
# the API), the programs, the image codecs module (LIBDIR/activecal/, found
# from the programs' own location or this prefix), datasets/FORMAT.md, the
# CMake package (find_package(activecal CONFIG)) and activecal.pc. A package
# built for a prefix is installed there: the libraries look for the codecs
# module under the prefix configured (CMAKE_INSTALL_PREFIX).
set(ACTIVECAL_LIBRARY_LAYERS geometry kinematics io dataset closed_form simulation detection refine report planning
    experiments)
set(activecal_exported activecal_api)
foreach(layer ${ACTIVECAL_LIBRARY_LAYERS})
  set_target_properties(activecal_${layer} PROPERTIES EXPORT_NAME ${layer})
  list(APPEND activecal_exported activecal_${layer})
endforeach()
install(TARGETS ${activecal_exported} EXPORT activecalTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
# estimation/recording (the ROS bag reader) is linked into activecal_import
# only, not installed as a library, so its headers stay out too.
install(DIRECTORY geometry kinematics estimation DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/activecal COMPONENT dev
        FILES_MATCHING PATTERN "*.h" PATTERN "recording" EXCLUDE)
install(DIRECTORY activecal/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/activecal COMPONENT dev
        FILES_MATCHING PATTERN "*.h")
set(ACTIVECAL_DATA_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/activecal/datasets)
install(FILES datasets/FORMAT.md DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/activecal COMPONENT runtime)
install(DIRECTORY datasets/scenarios datasets/robots datasets/experiments datasets/corridor datasets/box
        datasets/round DESTINATION ${ACTIVECAL_DATA_INSTALL_DIR} COMPONENT runtime)
install(FILES datasets/FORMAT.md DESTINATION ${ACTIVECAL_DATA_INSTALL_DIR} COMPONENT runtime)
set(ACTIVECAL_CONFIG_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/activecal)
set(ACTIVECAL_CODEC_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/activecal)
install(EXPORT activecalTargets NAMESPACE activecal:: DESTINATION ${ACTIVECAL_CONFIG_DIR} COMPONENT dev)
include(CMakePackageConfigHelpers)
configure_package_config_file(activecal/activecalConfig.cmake.in ${PROJECT_BINARY_DIR}/activecalConfig.cmake
                              INSTALL_DESTINATION ${ACTIVECAL_CONFIG_DIR}
                              PATH_VARS ACTIVECAL_CODEC_INSTALL_DIR ACTIVECAL_DATA_INSTALL_DIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/activecalConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/activecalConfig.cmake ${PROJECT_BINARY_DIR}/activecalConfigVersion.cmake
        DESTINATION ${ACTIVECAL_CONFIG_DIR} COMPONENT dev)
# Relocatable: the prefix from the .pc file's own folder.
file(RELATIVE_PATH ACTIVECAL_PC_TO_PREFIX ${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig ${CMAKE_INSTALL_PREFIX})
configure_file(activecal/activecal.pc.in ${PROJECT_BINARY_DIR}/activecal.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/activecal.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT dev)

# cpack -G DEB (from the build folder): one package with everything above,
# its Debian dependencies declared (the -dev packages the headers and static
# libraries need; dpkg-shlibdeps adds the programs' shared libraries).
set(CPACK_PACKAGE_NAME activecal)
set(CPACK_PACKAGE_VENDOR "activecal")
set(CPACK_PACKAGE_CONTACT "activecal maintainers <activecal@users.noreply.github.com>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Pose determination and joint calibration of a mobile-task robot (hand-eye, intrinsics, stations, sigmas)")
set(CPACK_PACKAGING_INSTALL_PREFIX ${CMAKE_INSTALL_PREFIX})
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS
    "libceres-dev (>= 2.1), libeigen3-dev (>= 3.3), libopencv-dev (>= 4.6), libopencv-contrib-dev (>= 4.6), libyaml-cpp-dev, libgoogle-glog-dev, libgflags-dev, liburdfdom-dev, python3 (>= 3.11), python3-numpy")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "gnuplot-nox")
include(CPack)
