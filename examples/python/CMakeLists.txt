# The Python module `trigrasp` (pybind11), built with -DTRIGRASP_BUILD_PYTHON=ON.
# Debian 12: apt-get install pybind11-dev python3-dev python3-numpy. Debian's interpreter is used
# (its numpy is the Debian package) unless -DPython_EXECUTABLE=... names another.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 REQUIRED CONFIG)
pybind11_add_module(trigrasp_python MODULE NO_EXTRAS trigrasp_python.cpp)  # NO_EXTRAS: no LTO, which links the planner for minutes
set_target_properties(trigrasp_python PROPERTIES OUTPUT_NAME trigrasp)
target_link_libraries(trigrasp_python PRIVATE trigrasp::io trigrasp::ik trigrasp_icub_planner_once trigrasp_project_options)
set(TRIGRASP_PYTHON_EXECUTABLE ${Python_EXECUTABLE} CACHE INTERNAL "the interpreter the module was built for")
