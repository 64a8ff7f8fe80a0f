# The include check must fail on a planted upward include and pass on the
# same tiny tree without it:
#
#   cmake -DACTIVECAL_SOURCE_DIR=<src> -DWORK_DIR=<scratch> -P planted_include_test.cmake
#
# The tree holds a dataset header including a refine header (upward), a
# closed-form test including the simulator (a later layer) and a program
# including a test header; each must be named in the check's output.
set(root "${WORK_DIR}/planted_tree")
file(REMOVE_RECURSE "${root}")
file(WRITE "${root}/estimation/dataset/legal.h" "#include \"geometry/rigid3.h\"\n#include \"kinematics/dh_arm.h\"\n")
file(WRITE "${root}/estimation/refine/legal.cc" "#include \"estimation/closed_form/line_solver.h\"\n")
file(WRITE "${root}/tests/estimation/detection/legal_test.cc" "#include \"estimation/simulation/render.h\"\n")

include("${ACTIVECAL_SOURCE_DIR}/tests/layout/run_layout_check.cmake")

run_layout_check("${ACTIVECAL_SOURCE_DIR}/tests/layout/check_includes.cmake" "${root}" rc text)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the check refused a tree with only legal includes:\n${text}")
endif()

file(WRITE "${root}/estimation/dataset/planted.h" "#include \"estimation/refine/problem.h\"\n")
file(WRITE "${root}/tests/estimation/closed_form/planted_test.cc" "#include \"estimation/simulation/simulate.h\"\n")
file(WRITE "${root}/apps/planted.cc" "#include \"tests/apps/app_runner.h\"\n")
run_layout_check("${ACTIVECAL_SOURCE_DIR}/tests/layout/check_includes.cmake" "${root}" rc text)
if(rc EQUAL 0)
  message(FATAL_ERROR "the check passed a tree with planted upward includes:\n${text}")
endif()
foreach(expected
    "estimation/dataset/planted.h: includes estimation/refine/problem.h (refine), which dataset may not use"
    "tests/estimation/closed_form/planted_test.cc: includes estimation/simulation/simulate.h (simulation), a layer above its own"
    "apps/planted.cc: includes tests/apps/app_runner.h")
  string(FIND "${text}" "${expected}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "the check's output does not name '${expected}':\n${text}")
  endif()
endforeach()
string(REGEX MATCH "layer rule broken \\(([0-9]+)\\)" _ "${text}")
if(NOT CMAKE_MATCH_1 EQUAL 3)
  message(FATAL_ERROR "expected exactly 3 violations (the legal includes stay legal):\n${text}")
endif()
message(STATUS "the planted upward includes were refused, the legal ones kept:\n${text}")
