# The opens check must pass a tiny tree that reads through the guard and
# fail, naming the line, once a raw std::ifstream is planted in it:
#
#   cmake -DACTIVECAL_SOURCE_DIR=<src> -DWORK_DIR=<scratch> -P planted_open_test.cmake
set(root "${WORK_DIR}/planted_open_tree")
file(REMOVE_RECURSE "${root}")
file(WRITE "${root}/estimation/io/input_guard.cc" "int fd = ::open(path, O_RDONLY);\n")
file(WRITE "${root}/estimation/refine/legal.cc"
     "auto bytes = ReadInputFile(path, InputKind::kDataset);\n// std::ifstream in a comment is no open\n")
file(WRITE "${root}/apps/common/legal.cc"
     "// guard-exempt: fsync of a file this program wrote\nconst int fd = ::open(p, O_RDONLY);\n")

include("${ACTIVECAL_SOURCE_DIR}/tests/layout/run_layout_check.cmake")

run_layout_check("${ACTIVECAL_SOURCE_DIR}/tests/layout/check_opens.cmake" "${root}" rc text)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the check refused a tree that reads only through the guard:\n${text}")
endif()
file(WRITE "${root}/estimation/closed_form/planted.cc" "void F() {\n  std::ifstream in(path);\n}\n")
file(WRITE "${root}/apps/planted.cc" "cv::FileStorage fs(path, cv::FileStorage::READ);\n")
run_layout_check("${ACTIVECAL_SOURCE_DIR}/tests/layout/check_opens.cmake" "${root}" rc text)
if(rc EQUAL 0)
  message(FATAL_ERROR "the check passed a tree with a planted raw ifstream:\n${text}")
endif()
foreach(expected "estimation/closed_form/planted.cc:2: opens a file outside the input guard"
                 "apps/planted.cc:1: opens a file outside the input guard")
  string(FIND "${text}" "${expected}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "the check did not name '${expected}':\n${text}")
  endif()
endforeach()
message(STATUS "the opens check refuses a planted raw ifstream and passes the tree without it")
