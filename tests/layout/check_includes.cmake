# The layer rule of the tree: no file includes a folder above its own.
#
#   cmake -DACTIVECAL_ROOT=<source dir> -P tests/layout/check_includes.cmake
#
# exits non-zero and names every offending `#include "..."` (file, line,
# what it includes, what its folder may include). The top-level
# CMakeLists.txt runs the same check at configure time, and the suite runs it
# as the ctest test `Layout.NoUpwardIncludes`.
#
# Libraries (what each folder may include besides itself; the CMake targets
# link exactly these):
#   geometry     -
#   kinematics   geometry
#   io           geometry
#   dataset      io kinematics geometry
#   closed_form  dataset ...
#   simulation   dataset ...
#   detection    dataset ...
#   recording    detection dataset ...
#   refine       closed_form dataset ...
#   report       refine detection closed_form dataset ...
#   planning     refine simulation closed_form dataset ...
#   experiments  planning refine simulation closed_form dataset ...
#   api          (activecal/, the public API) everything above
#   python       (python/, the bindings) api and everything above it
#   apps         everything above but python
# Tests (tests/<folder> mirrors <folder>) may include their own layer and any
# layer before it in the order geometry, kinematics, io, dataset, closed_form,
# simulation, detection, recording, refine, report, planning, experiments, api, python,
# apps: lower layers
# serve as fixtures (a detector's test renders its images with the
# simulator), never higher ones. tests/fuzz counts as apps (its targets
# cover every reader, the programs' flag files included), tests/benchmarks as
# experiments.

cmake_policy(SET CMP0057 NEW)
set(_layers geometry kinematics io dataset closed_form simulation detection recording refine report planning experiments api
    python apps)
set(_allowed_geometry "")
set(_allowed_kinematics geometry)
set(_allowed_io geometry)
set(_allowed_dataset io kinematics geometry)
set(_allowed_closed_form dataset io kinematics geometry)
set(_allowed_simulation dataset io kinematics geometry)
set(_allowed_detection dataset io kinematics geometry)
set(_allowed_recording detection dataset io kinematics geometry)
set(_allowed_refine closed_form dataset io kinematics geometry)
set(_allowed_planning refine simulation closed_form dataset io kinematics geometry)
set(_allowed_experiments planning refine simulation closed_form dataset io kinematics geometry)
set(_allowed_report refine detection closed_form dataset io kinematics geometry)
set(_allowed_api experiments planning report refine detection simulation closed_form dataset io kinematics geometry)
set(_allowed_python api experiments planning report refine detection simulation closed_form dataset io kinematics
    geometry)
set(_allowed_apps api experiments planning report refine recording detection simulation closed_form dataset io kinematics
    geometry)

# The layer of a path relative to the root ("" when outside every layer),
# and whether it is test code.
function(_activecal_layer_of rel out_layer out_is_test)
  set(is_test FALSE)
  set(path "${rel}")
  if(path MATCHES "^tests/")
    set(is_test TRUE)
    string(REGEX REPLACE "^tests/" "" path "${path}")
    if(path MATCHES "^fuzz/")
      set(${out_layer} apps PARENT_SCOPE)
      set(${out_is_test} TRUE PARENT_SCOPE)
      return()
    elseif(path MATCHES "^benchmarks/")
      set(${out_layer} experiments PARENT_SCOPE)
      set(${out_is_test} TRUE PARENT_SCOPE)
      return()
    endif()
  endif()
  set(layer "")
  if(path MATCHES "^(geometry|kinematics|python|apps)/")
    string(REGEX REPLACE "^([a-z_]+)/.*" "\\1" layer "${path}")
  elseif(path MATCHES "^activecal/")
    set(layer api)
  elseif(path MATCHES "^estimation/([a-z_]+)/")
    string(REGEX REPLACE "^estimation/([a-z_]+)/.*" "\\1" layer "${path}")
    if(NOT layer IN_LIST _layers OR layer STREQUAL "apps")
      set(layer "estimation/${layer}")
    endif()
  elseif(path MATCHES "^estimation/")
    set(layer "estimation")
  endif()
  set(${out_layer} "${layer}" PARENT_SCOPE)
  set(${out_is_test} ${is_test} PARENT_SCOPE)
endfunction()

# Appends one line per violation in the tree at `root` to `out_var`.
function(activecal_check_includes root out_var)
  file(GLOB_RECURSE files RELATIVE "${root}"
       "${root}/geometry/*.h" "${root}/geometry/*.cc"
       "${root}/kinematics/*.h" "${root}/kinematics/*.cc"
       "${root}/estimation/*.h" "${root}/estimation/*.cc"
       "${root}/activecal/*.h" "${root}/activecal/*.cc"
       "${root}/python/*.h" "${root}/python/*.cc"
       "${root}/apps/*.h" "${root}/apps/*.cc"
       "${root}/tests/*.h" "${root}/tests/*.cc")
  list(SORT files)
  set(problems "")
  foreach(rel IN LISTS files)
    _activecal_layer_of("${rel}" layer is_test)
    if(NOT layer IN_LIST _layers)
      list(APPEND problems "${rel}: lies in no layer folder (${layer}/): estimation/ code lives in one of io, dataset, closed_form, simulation, detection, recording, refine, report, planning, experiments")
      continue()
    endif()
    list(FIND _layers "${layer}" rank)
    file(STRINGS "${root}/${rel}" lines REGEX "^[ \t]*#[ \t]*include[ \t]*\"")
    foreach(line IN LISTS lines)
      string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*\"([^\"]*)\".*" "\\1" inc "${line}")
      if(NOT inc MATCHES "/")
        continue()  # a file beside it (none in this tree; allowed)
      endif()
      _activecal_layer_of("${inc}" inc_layer inc_is_test)
      if(inc_is_test AND NOT is_test)
        list(APPEND problems "${rel}: includes ${inc}: library and program code never includes tests/")
        continue()
      endif()
      if(NOT inc_layer IN_LIST _layers)
        list(APPEND problems "${rel}: includes ${inc}, which lies in no layer folder")
        continue()
      endif()
      if(inc_layer STREQUAL layer)
        continue()
      endif()
      if(is_test)
        list(FIND _layers "${inc_layer}" inc_rank)
        if(inc_rank GREATER rank)
          list(APPEND problems "${rel}: includes ${inc} (${inc_layer}), a layer above its own (${layer}): tests of ${layer} may use only ${layer} and the layers before it")
        endif()
      elseif(NOT inc_layer IN_LIST _allowed_${layer})
        string(REPLACE ";" ", " allowed "${_allowed_${layer}}")
        if(allowed STREQUAL "")
          set(allowed "nothing else")
        endif()
        list(APPEND problems "${rel}: includes ${inc} (${inc_layer}), which ${layer} may not use (it may include ${allowed})")
      endif()
    endforeach()
  endforeach()
  set(${out_var} "${problems}" PARENT_SCOPE)
endfunction()

if(CMAKE_SCRIPT_MODE_FILE AND CMAKE_SCRIPT_MODE_FILE STREQUAL CMAKE_CURRENT_LIST_FILE)
  if(NOT ACTIVECAL_ROOT)
    message(FATAL_ERROR "usage: cmake -DACTIVECAL_ROOT=<source dir> -P check_includes.cmake")
  endif()
  activecal_check_includes("${ACTIVECAL_ROOT}" problems)
  if(problems)
    list(LENGTH problems n)
    string(REPLACE ";" "\n  " text "${problems}")
    message(FATAL_ERROR "layer rule broken (${n}):\n  ${text}")
  endif()
  message(STATUS "layer rule: no upward include")
endif()
