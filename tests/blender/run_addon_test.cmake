# Runs tests/blender/addon_test.py under Blender; says it is skipped (ctest's
# SKIP_REGULAR_EXPRESSION) when there is no Blender.
if(NOT BLENDER OR NOT EXISTS "${BLENDER}")
  message("blender not found: the add-on test is skipped (scripts/install-deps.sh installs Debian's blender)")
  return()
endif()
execute_process(COMMAND ${BLENDER} -b --factory-startup -t 2 --python ${SCRIPT} -- --ember ${EMBER} --vdb ${VDB} --out ${OUT}
                RESULT_VARIABLE r)
if(NOT r EQUAL 0)
  message(FATAL_ERROR "addon_test.py failed (${r})")
endif()
