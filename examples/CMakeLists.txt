# activecal's examples, built against an INSTALLED activecal, out of the
# source tree (as ceres-solver's examples/):
#
#   cmake --install build --prefix P
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=P && cmake --build build-examples
#   build-examples/eye_in_hand_from_arrays
#   build-examples/custom_residual
#   build-examples/monte_carlo --trials=20
#
#   eye_in_hand_from_arrays  the public API (activecal/activecal.h): a
#                            calibration from arrays, its sigmas, the verdict
#   custom_residual          a residual of one's own (a tape measure on the
#                            hand-eye) added to the joint refinement's Ceres
#                            problem before it is solved
#   monte_carlo              a Monte Carlo of one's own scene file: the
#                            error against the truth beside the sigma claimed
cmake_minimum_required(VERSION 3.16)
project(activecal_examples LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(activecal 0.1 CONFIG REQUIRED)
foreach(example eye_in_hand_from_arrays custom_residual monte_carlo)
  add_executable(${example} ${example}.cc)
  target_link_libraries(${example} PRIVATE activecal::activecal)
  # The scenes installed with the package (PREFIX/share/activecal/datasets).
  target_compile_definitions(${example} PRIVATE ACTIVECAL_DATA_DIR="${activecal_DATA_DIR}")
endforeach()
