# The main example, installed as trigrasp-plan.
add_executable(trigrasp-plan trigrasp_plan.cpp)
target_link_libraries(trigrasp-plan PRIVATE trigrasp::io trigrasp::ik trigrasp::quality trigrasp_icub_planner_once trigrasp_project_options)
if(TARGET trigrasp::urdf)
  target_link_libraries(trigrasp-plan PRIVATE trigrasp::urdf)
  target_compile_definitions(trigrasp-plan PRIVATE TRIGRASP_PLAN_HAS_URDF=1)
endif()
install(TARGETS trigrasp-plan RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The Python module (examples/python), on request: it needs pybind11 and numpy.
option(TRIGRASP_BUILD_PYTHON "Build the trigrasp Python module (Debian: pybind11-dev python3-dev python3-numpy)" OFF)
if(TRIGRASP_BUILD_PYTHON)
  add_subdirectory(python)
endif()
