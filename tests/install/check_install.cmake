# `cmake --install` into a scratch prefix, then the installed binary run from elsewhere: it must
# report and use the installed data (schemas, default tables, scenes), not the source tree's.
# Arguments: -DBUILD=<build dir> -DPREFIX=<scratch prefix>.
file(REMOVE_RECURSE ${PREFIX})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD} --prefix ${PREFIX}
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(rc)
  message(FATAL_ERROR "cmake --install failed (${rc}): ${err}")
endif()
set(bin ${PREFIX}/bin/wovenform)
set(data ${PREFIX}/share/wovenform/data)
foreach(f ${bin} ${data}/schemas/scene.schema.json ${data}/tables/cao2008_plain_glass/tables.json
          ${data}/scenes/square_box.json ${data}/weaves/plain_glass.json)
  if(NOT EXISTS ${f})
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()
execute_process(COMMAND ${bin} --version OUTPUT_VARIABLE version RESULT_VARIABLE rc)
string(FIND "${version}" "data: ${data}" at)
if(rc OR at EQUAL -1)
  message(FATAL_ERROR "the installed binary does not take the installed data: ${version}")
endif()
# A drape (milliseconds) and a check from a directory outside both trees, on installed inputs.
file(MAKE_DIRECTORY ${PREFIX}/work)
execute_process(COMMAND ${bin} --quiet drape ${data}/scenes/square_box.json -o out
                WORKING_DIRECTORY ${PREFIX}/work RESULT_VARIABLE rc ERROR_VARIABLE err)
if(rc OR NOT EXISTS ${PREFIX}/work/out/summary.json)
  message(FATAL_ERROR "installed drape failed (${rc}): ${err}")
endif()
execute_process(COMMAND ${bin} check ${data}/weaves/plain_glass.json
                WORKING_DIRECTORY ${PREFIX}/work RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(rc)
  message(FATAL_ERROR "installed check failed (${rc}): ${err}")
endif()
file(REMOVE_RECURSE ${PREFIX})
