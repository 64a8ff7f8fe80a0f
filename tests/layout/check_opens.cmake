# The input guard is the one way in: no library or program source outside
# estimation/io/ (the library that holds it, input_guard.h) opens a file to
# read it.
#
#   cmake -DACTIVECAL_ROOT=<source dir> -P tests/layout/check_opens.cmake
#
# exits non-zero and names every offending line (file, line number, what it
# calls). Looked for: std::ifstream / std::fstream, fopen / freopen,
# YAML::LoadFile, cv::imread, cv::VideoCapture, cv::FileStorage read from a
# path (READ without MEMORY), urdf::parseURDFFile, and a POSIX open for
# reading (O_RDONLY). A line that reads back what the program itself wrote
# (the output transaction's fsync, a child's /dev/null) carries the comment
# `guard-exempt:` and its reason, on the line or the one before. The suite
# runs it as `Layout.OnlyTheGuardOpensFiles`, and on a planted raw ifstream
# as `Layout.OpensCheckRefusesAPlantedIfstream`.

function(activecal_check_opens root out_var)
  file(GLOB_RECURSE files RELATIVE "${root}"
       "${root}/geometry/*.h" "${root}/geometry/*.cc"
       "${root}/kinematics/*.h" "${root}/kinematics/*.cc"
       "${root}/estimation/*.h" "${root}/estimation/*.cc"
       "${root}/activecal/*.h" "${root}/activecal/*.cc"
       "${root}/python/*.h" "${root}/python/*.cc"
       "${root}/apps/*.h" "${root}/apps/*.cc")
  list(SORT files)
  set(pattern "std::ifstream|std::fstream|[^a-z_]ifstream[ (]|fopen[ ]*\\(|freopen[ ]*\\(|YAML::LoadFile|cv::imread|VideoCapture|parseURDFFile|O_RDONLY|FileStorage::READ")
  set(problems "")
  foreach(rel IN LISTS files)
    if(rel MATCHES "^estimation/io/")
      continue()
    endif()
    file(STRINGS "${root}/${rel}" lines)
    set(number 0)
    set(previous "")
    foreach(line IN LISTS lines)
      math(EXPR number "${number} + 1")
      string(REGEX REPLACE "//.*" "" code "${line}")
      if(code MATCHES "${pattern}" AND NOT (code MATCHES "FileStorage::READ" AND code MATCHES "MEMORY"))
        if(NOT line MATCHES "guard-exempt:" AND NOT previous MATCHES "guard-exempt:")
          string(STRIP "${code}" shown)
          list(APPEND problems "${rel}:${number}: opens a file outside the input guard (estimation/io/input_guard.h): ${shown}")
        endif()
      endif()
      set(previous "${line}")
    endforeach()
  endforeach()
  set(${out_var} "${problems}" PARENT_SCOPE)
endfunction()

if(CMAKE_SCRIPT_MODE_FILE AND DEFINED ACTIVECAL_ROOT)
  activecal_check_opens("${ACTIVECAL_ROOT}" problems)
  if(problems)
    string(REPLACE ";" "\n" text "${problems}")
    message(FATAL_ERROR "files opened outside the input guard:\n${text}")
  endif()
  message(STATUS "every file is read through the input guard")
endif()
