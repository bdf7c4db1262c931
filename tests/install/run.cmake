set(prefix ${BUILD}/install-test/prefix)
set(work ${BUILD}/install-test/consumer)
file(REMOVE_RECURSE ${BUILD}/install-test)
foreach(step
    "${CMAKE_COMMAND};--install;${BUILD};--prefix;${prefix}"
    "${CMAKE_COMMAND};-S;${SRC};-B;${work};-DCMAKE_PREFIX_PATH=${prefix}"
    "${CMAKE_COMMAND};--build;${work}"
    "${work}/consumer"
    "${work}/consumer_cpp")
  execute_process(COMMAND ${step} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "install consumer step failed (${rc}): ${step}")
  endif()
endforeach()
