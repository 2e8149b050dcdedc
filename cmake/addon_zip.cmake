# Packs addon/ as package "vct" plus the native module into BIN/vct-addon.zip.
set(stage ${BIN}/addon_zip_stage)
file(REMOVE_RECURSE ${stage})
file(COPY ${SRC}/addon/ DESTINATION ${stage}/vct PATTERN __pycache__ EXCLUDE)
file(COPY ${MODULE} DESTINATION ${stage}/vct/native)
execute_process(COMMAND ${CMAKE_COMMAND} -E tar cf ${BIN}/vct-addon.zip --format=zip vct
                WORKING_DIRECTORY ${stage} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "zip failed")
endif()
