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

# Optional components: each a header set with its own dependency and its own INTERFACE target.
# quality: Ferrari-Canny epsilon and wrench-space volume (trigrasp/quality.hpp), needs qhull.
find_package(Qhull QUIET)
if(TARGET Qhull::qhull_r)
  add_library(trigrasp_quality INTERFACE)
  add_library(trigrasp::quality ALIAS trigrasp_quality)
  set_target_properties(trigrasp_quality PROPERTIES EXPORT_NAME quality)
  target_link_libraries(trigrasp_quality INTERFACE trigrasp Qhull::qhull_r)
  list(APPEND TRIGRASP_EXPORTED_TARGETS trigrasp_quality)
else()
  message(WARNING "qhull not found (apt-get install libqhull-dev): trigrasp::quality is not available")
endif()

# io: the PCD reader and writer (trigrasp/io/pcd.hpp) needs liblzf for binary_compressed data.
# (trigrasp/io/obj.hpp needs nothing and is usable from the core target.)
find_package(liblzf QUIET)
if(TARGET liblzf::liblzf)
  add_library(trigrasp_io INTERFACE)
  add_library(trigrasp::io ALIAS trigrasp_io)
  set_target_properties(trigrasp_io PROPERTIES EXPORT_NAME io)
  target_link_libraries(trigrasp_io INTERFACE trigrasp liblzf::liblzf)
  list(APPEND TRIGRASP_EXPORTED_TARGETS trigrasp_io)
else()
  message(WARNING "liblzf not found (apt-get install liblzf-dev): trigrasp::io (PCD reader) is not available")
endif()

# ik: hand inverse kinematics (trigrasp/ik/), and everything built on it, needs NLopt (SLSQP).
find_package(NLopt QUIET)
if(TARGET NLopt::nlopt)
  add_library(trigrasp_ik INTERFACE)
  add_library(trigrasp::ik ALIAS trigrasp_ik)
  set_target_properties(trigrasp_ik PROPERTIES EXPORT_NAME ik)
  target_link_libraries(trigrasp_ik INTERFACE trigrasp NLopt::nlopt)
  list(APPEND TRIGRASP_EXPORTED_TARGETS trigrasp_ik)
else()
  message(WARNING "NLopt not found (apt-get install libnlopt-dev): trigrasp::ik (hand IK) is not available")
endif()

# urdf: a hand read from a URDF (trigrasp/hand/urdf_hand.hpp), needs urdfdom.
find_package(urdfdom QUIET)
if(TARGET urdfdom::urdfdom_model)
  add_library(trigrasp_urdf INTERFACE)
  add_library(trigrasp::urdf ALIAS trigrasp_urdf)
  set_target_properties(trigrasp_urdf PROPERTIES EXPORT_NAME urdf)
  target_link_libraries(trigrasp_urdf INTERFACE trigrasp urdfdom::urdfdom_model)
  list(APPEND TRIGRASP_EXPORTED_TARGETS trigrasp_urdf)
else()
  message(WARNING "urdfdom not found (apt-get install liburdfdom-dev): trigrasp::urdf (URDF hands) is not available")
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
if(TARGET trigrasp::quality AND TARGET Qhull::qhull_r)
  set(trigrasp_quality_FOUND TRUE)
else()
  set(trigrasp_quality_FOUND FALSE)
endif()
if(TARGET trigrasp::io AND TARGET liblzf::liblzf)
  set(trigrasp_io_FOUND TRUE)
else()
  set(trigrasp_io_FOUND FALSE)
endif()
if(TARGET trigrasp::ik AND TARGET NLopt::nlopt)
  set(trigrasp_ik_FOUND TRUE)
else()
  set(trigrasp_ik_FOUND FALSE)
endif()
if(TARGET trigrasp::urdf AND TARGET urdfdom::urdfdom_model)
  set(trigrasp_urdf_FOUND TRUE)
else()
  set(trigrasp_urdf_FOUND FALSE)
endif()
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

# ---- settings for trigrasp's own binaries ------------------------------------------------------
add_library(trigrasp_project_options INTERFACE)
target_compile_options(trigrasp_project_options INTERFACE -Wall -Wextra -Wpedantic
  $<$<BOOL:${TRIGRASP_WARNINGS_AS_ERRORS}>:-Werror>)
if(TRIGRASP_SANITIZE)
  target_compile_options(trigrasp_project_options INTERFACE
    -fsanitize=${TRIGRASP_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(trigrasp_project_options INTERFACE -fsanitize=${TRIGRASP_SANITIZE})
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
