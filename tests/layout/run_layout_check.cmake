# run_layout_check(SCRIPT ROOT OUT_RC OUT_TEXT): runs a layout check script
# (check_includes.cmake, check_opens.cmake) on the tree at ROOT, for the
# planted-tree tests.
function(run_layout_check script root out_rc out_text)
  execute_process(COMMAND "${CMAKE_COMMAND}" "-DACTIVECAL_ROOT=${root}" -P "${script}"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(${out_rc} "${rc}" PARENT_SCOPE)
  set(${out_text} "${out}${err}" PARENT_SCOPE)
endfunction()
