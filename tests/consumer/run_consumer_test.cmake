# Installs the trigrasp build tree into a fresh prefix, then configures, builds and runs the
# consumer project against it with find_package(trigrasp).
file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}")
  endif()
endfunction()
run(${CMAKE_COMMAND} --install ${TRIGRASP_BUILD_DIR} --prefix ${prefix})
if(NOT EXISTS ${prefix}/share/cmake/trigrasp/trigraspConfigVersion.cmake)
  message(FATAL_ERROR "no architecture-independent version file under share/cmake/trigrasp")
endif()
run(${CMAKE_COMMAND} -S ${CONSUMER_SOURCE_DIR} -B ${WORK_DIR}/build -G ${GENERATOR}
    -DCMAKE_CXX_COMPILER=${CXX_COMPILER} -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release)
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run(${WORK_DIR}/build/consumer)
run(${WORK_DIR}/build/plan_consumer)
