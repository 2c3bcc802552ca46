cmake_minimum_required(VERSION 3.21)
project(trigrasp VERSION 0.1.0
  DESCRIPTION "Three-finger precision grasps on incomplete single-view point clouds"
  LANGUAGES CXX)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Tests, examples and benchmarks are on by default only when trigrasp is the top-level project,
# so a parent project that adds it with add_subdirectory or FetchContent builds none of them.
option(TRIGRASP_BUILD_TESTS "Build the trigrasp tests" ${PROJECT_IS_TOP_LEVEL})
option(TRIGRASP_BUILD_EXAMPLES "Build the trigrasp examples" ${PROJECT_IS_TOP_LEVEL})
option(TRIGRASP_BUILD_BENCHMARKS "Build the trigrasp benchmarks (needs Google Benchmark)" ${PROJECT_IS_TOP_LEVEL})
option(TRIGRASP_WARNINGS_AS_ERRORS "Treat compiler warnings as errors in trigrasp's own targets" OFF)
set(TRIGRASP_SANITIZE "" CACHE STRING
  "Sanitizers for trigrasp's own targets, e.g. address,undefined (empty: none)")
set(TRIGRASP_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
  "Third-party test data (YCB meshes, sensor clouds, URDFs, views) read by tests and benchmarks")

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nanoflann 1.4 REQUIRED)

# The core: header-only, needs Eigen and nanoflann (and threads).
add_library(trigrasp INTERFACE)
add_library(trigrasp::trigrasp ALIAS trigrasp)
target_compile_features(trigrasp INTERFACE cxx_std_20)
target_include_directories(trigrasp INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(trigrasp INTERFACE Eigen3::Eigen nanoflann::nanoflann Threads::Threads)
set(TRIGRASP_EXPORTED_TARGETS trigrasp)

# Optional components: each a header set with its own dependency and its own INTERFACE target
# trigrasp::<name>, available when the dependency's imported target exists.
function(trigrasp_component name dependency_target debian_package what)
  if(TARGET ${dependency_target})
    add_library(trigrasp_${name} INTERFACE)
    add_library(trigrasp::${name} ALIAS trigrasp_${name})
    set_target_properties(trigrasp_${name} PROPERTIES EXPORT_NAME ${name})
    target_link_libraries(trigrasp_${name} INTERFACE trigrasp ${dependency_target})
    set(TRIGRASP_EXPORTED_TARGETS ${TRIGRASP_EXPORTED_TARGETS} trigrasp_${name} PARENT_SCOPE)
  else()
    message(WARNING "${dependency_target} not found (apt-get install ${debian_package}): trigrasp::${name} (${what}) is not available")
  endif()
endfunction()
find_package(Qhull QUIET)
find_package(liblzf QUIET)
find_package(NLopt QUIET)
find_package(urdfdom QUIET)
trigrasp_component(quality Qhull::qhull_r libqhull-dev "epsilon quality, trigrasp/quality.hpp")
trigrasp_component(io liblzf::liblzf liblzf-dev "PCD reader, trigrasp/io/pcd.hpp; io/obj.hpp needs nothing")
trigrasp_component(ik NLopt::nlopt libnlopt-dev "hand and arm IK and the planner, trigrasp/ik/, pipeline.hpp")
trigrasp_component(urdf urdfdom::urdfdom_model liburdfdom-dev "hands and arms from URDF")

# trigrasp::icub_planner: the iCub planner compiled once per consuming target, in a source file
# of its own (trigrasp/planner/icub_planner.hpp), so that the files calling plan() compile in a
# fraction of the time. Still no library to build or install: the source is a header's sibling.
# Link it PRIVATE from the targets that are programs (an executable, a shared library), not from
# a static library that a program also links: each target that links it compiles the source.
if(TARGET trigrasp_ik)
  add_library(trigrasp_icub_planner INTERFACE)
  add_library(trigrasp::icub_planner ALIAS trigrasp_icub_planner)
  set_target_properties(trigrasp_icub_planner PROPERTIES EXPORT_NAME icub_planner)
  target_link_libraries(trigrasp_icub_planner INTERFACE trigrasp_ik)
  target_compile_definitions(trigrasp_icub_planner INTERFACE TRIGRASP_EXTERN_ICUB_PLANNER)
  if(IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}")
    set(_trigrasp_installed_includes "${CMAKE_INSTALL_INCLUDEDIR}")
  else()
    set(_trigrasp_installed_includes "$<INSTALL_PREFIX>/${CMAKE_INSTALL_INCLUDEDIR}")
  endif()
  target_sources(trigrasp_icub_planner INTERFACE
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include/trigrasp/planner/icub_planner.cpp>
    $<INSTALL_INTERFACE:${_trigrasp_installed_includes}/trigrasp/planner/icub_planner.cpp>)
  list(APPEND TRIGRASP_EXPORTED_TARGETS trigrasp_icub_planner)
endif()

# ---- install and export ----------------------------------------------------------------------
install(TARGETS ${TRIGRASP_EXPORTED_TARGETS} EXPORT trigraspTargets)
install(DIRECTORY include/trigrasp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(TRIGRASP_CMAKE_DIR ${CMAKE_INSTALL_DATADIR}/cmake/trigrasp)  # header-only: arch-independent
install(EXPORT trigraspTargets NAMESPACE trigrasp:: DESTINATION ${TRIGRASP_CMAKE_DIR})
# The config template is written here rather than kept as a file: the top level holds only
# include/, tests/, examples/, benchmarks/ and this file.
file(WRITE ${PROJECT_BINARY_DIR}/trigraspConfig.cmake.in [=[
# trigrasp package configuration: find_package(trigrasp) gives the INTERFACE target
# trigrasp::trigrasp (header-only core: Eigen 3.4 and nanoflann).
@PACKAGE_INIT@

include(CMakeFindDependencyMacro)
find_dependency(Threads)
find_dependency(Eigen3 3.4 NO_MODULE)
find_dependency(nanoflann 1.4)

# Optional components' dependencies: looked for quietly; a component is found when both its
# dependency and its target are there. find_package(trigrasp REQUIRED COMPONENTS quality).
find_package(Qhull QUIET)
find_package(liblzf QUIET)
find_package(NLopt QUIET)
find_package(urdfdom QUIET)

include("${CMAKE_CURRENT_LIST_DIR}/trigraspTargets.cmake")
set(trigrasp_core_FOUND TRUE)
set(_trigrasp_components quality io ik urdf icub_planner)
set(_trigrasp_dependencies Qhull::qhull_r liblzf::liblzf NLopt::nlopt urdfdom::urdfdom_model NLopt::nlopt)
foreach(component dependency IN ZIP_LISTS _trigrasp_components _trigrasp_dependencies)
  if(TARGET trigrasp::${component} AND TARGET ${dependency})
    set(trigrasp_${component}_FOUND TRUE)
  else()
    set(trigrasp_${component}_FOUND FALSE)
  endif()
endforeach()
check_required_components(trigrasp)
]=])
configure_package_config_file(${PROJECT_BINARY_DIR}/trigraspConfig.cmake.in
  ${PROJECT_BINARY_DIR}/trigraspConfig.cmake
  INSTALL_DESTINATION ${TRIGRASP_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/trigraspConfigVersion.cmake
  COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES
  ${PROJECT_BINARY_DIR}/trigraspConfig.cmake
  ${PROJECT_BINARY_DIR}/trigraspConfigVersion.cmake
  DESTINATION ${TRIGRASP_CMAKE_DIR})
install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})

# pkg-config, for builds without CMake: `pkg-config --cflags --libs trigrasp` gives the core's
# flags (C++20, Eigen, nanoflann, threads); trigrasp-<component> adds a component's library
# (trigrasp-ik: NLopt, trigrasp-io: liblzf, trigrasp-quality: Qhull, trigrasp-urdf: urdfdom).
# Header-only, so the files go to share/pkgconfig; the prefix is found from the file's own
# place (${pcfiledir}), so an installed tree can be moved.
if(IS_ABSOLUTE "${CMAKE_INSTALL_DATADIR}")
  set(TRIGRASP_PC_PREFIX "${CMAKE_INSTALL_PREFIX}")
else()
  file(RELATIVE_PATH _trigrasp_pc_up "/p/${CMAKE_INSTALL_DATADIR}/pkgconfig" "/p")
  string(REGEX REPLACE "/$" "" _trigrasp_pc_up "${_trigrasp_pc_up}")
  set(TRIGRASP_PC_PREFIX "\${pcfiledir}/${_trigrasp_pc_up}")
endif()
if(IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}")
  set(TRIGRASP_PC_INCLUDEDIR "${CMAKE_INSTALL_INCLUDEDIR}")
else()
  set(TRIGRASP_PC_INCLUDEDIR "\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}")
endif()
function(trigrasp_pkg_config name requires description)
  file(CONFIGURE OUTPUT ${PROJECT_BINARY_DIR}/pkgconfig/${name}.pc @ONLY CONTENT [=[
prefix=@TRIGRASP_PC_PREFIX@
includedir=@TRIGRASP_PC_INCLUDEDIR@

Name: @name@
Description: @description@
Version: @PROJECT_VERSION@
Requires: @requires@
Cflags: -std=c++20 -pthread -I${includedir}
Libs: -pthread
]=])
  install(FILES ${PROJECT_BINARY_DIR}/pkgconfig/${name}.pc DESTINATION ${CMAKE_INSTALL_DATADIR}/pkgconfig)
endfunction()
trigrasp_pkg_config(trigrasp "eigen3 >= 3.4, nanoflann >= 1.4" "${PROJECT_DESCRIPTION}")
trigrasp_pkg_config(trigrasp-ik "trigrasp = ${PROJECT_VERSION}, nlopt" "trigrasp's hand and arm IK and the planner")
trigrasp_pkg_config(trigrasp-io "trigrasp = ${PROJECT_VERSION}, liblzf" "trigrasp's PCD reader")
trigrasp_pkg_config(trigrasp-quality "trigrasp = ${PROJECT_VERSION}, qhull_r" "trigrasp's epsilon quality")
trigrasp_pkg_config(trigrasp-urdf "trigrasp = ${PROJECT_VERSION}, urdfdom" "trigrasp's hands and arms from URDF")

# ---- settings for trigrasp's own binaries ------------------------------------------------------
add_library(trigrasp_project_options INTERFACE)
target_compile_options(trigrasp_project_options INTERFACE -Wall -Wextra -Wpedantic
  $<$<BOOL:${TRIGRASP_WARNINGS_AS_ERRORS}>:-Werror>)
if(TRIGRASP_SANITIZE)
  target_compile_options(trigrasp_project_options INTERFACE
    -fsanitize=${TRIGRASP_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(trigrasp_project_options INTERFACE -fsanitize=${TRIGRASP_SANITIZE})
endif()

# trigrasp's own programs share one compiled iCub planner: the same source as
# trigrasp::icub_planner, compiled once for all of them instead of once per program.
if(TARGET trigrasp_ik)
  add_library(trigrasp_icub_planner_once STATIC include/trigrasp/planner/icub_planner.cpp)
  target_link_libraries(trigrasp_icub_planner_once PUBLIC trigrasp_ik trigrasp_project_options)
  target_compile_definitions(trigrasp_icub_planner_once PUBLIC TRIGRASP_EXTERN_ICUB_PLANNER)
  set_target_properties(trigrasp_icub_planner_once PROPERTIES POSITION_INDEPENDENT_CODE ON)  # the Python module links it
endif()

if(TRIGRASP_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(TRIGRASP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TRIGRASP_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
