cmake_minimum_required(VERSION 3.16)
project(activecal VERSION 0.1.0 LANGUAGES CXX)

# activecal: pose determination and joint calibration of a mobile-task robot
# (Jin, Park and Lee, "Pose Determination of a Mobile-Task Robot Using an
# Active Calibration of the Landmark").

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ACTIVECAL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ACTIVECAL_BUILD_TESTS "Build the GoogleTest suite" ON)
option(ACTIVECAL_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(ACTIVECAL_FUZZ "Build the libFuzzer targets in tests/fuzz (needs clang)" OFF)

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
add_subdirectory(apps)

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
