# libFuzzer targets, only on request and with clang (tests/fuzz/CMakeLists.txt).
option(TRIGRASP_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
if(TRIGRASP_FUZZ)
  add_subdirectory(fuzz)
  return()
endif()

find_package(doctest REQUIRED)
include(doctest)

# Unit tests: one executable, every doctest case registered with ctest on its own.
add_executable(trigrasp_tests
  test_main.cpp
  test_cloud.cpp
  test_normals.cpp
  test_sampling.cpp
  test_contact_costs.cpp
  test_force_closure.cpp
  test_search.cpp
  test_io_pcd.cpp
  test_io_ply_xyz.cpp
  test_geometry.cpp
  test_hand.cpp
  test_hand_ik.cpp
  test_ik_surface.cpp
  test_urdf_input.cpp
  test_arm.cpp
  test_completion.cpp
  test_planner.cpp
  test_planner_policies.cpp
  test_report.cpp
  test_approach.cpp
  test_eval.cpp
  test_object_generator.cpp
  test_bad_input.cpp
  test_version.cpp)
target_link_libraries(trigrasp_tests PRIVATE trigrasp::trigrasp trigrasp::quality trigrasp::io trigrasp::ik trigrasp::urdf trigrasp_icub_planner_once doctest::doctest
  trigrasp_project_options)
target_include_directories(trigrasp_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/examples)
target_compile_definitions(trigrasp_tests PRIVATE TRIGRASP_CMAKE_PROJECT_VERSION="${PROJECT_VERSION}")
doctest_discover_tests(trigrasp_tests)

# Tests on the third-party data (../shared/data): their own executable, disabled, loudly, when
# the data folder is missing, so that a missing folder never passes for a green run.
add_executable(trigrasp_data_tests test_main.cpp test_data_force_closure.cpp test_data_io.cpp test_data_urdf.cpp test_data_eval.cpp)
target_link_libraries(trigrasp_data_tests PRIVATE trigrasp::trigrasp trigrasp::quality trigrasp::io trigrasp::ik trigrasp::urdf trigrasp_icub_planner_once doctest::doctest
  trigrasp_project_options)
target_include_directories(trigrasp_data_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(trigrasp_data_tests PRIVATE TRIGRASP_TEST_DATA_DIR="${TRIGRASP_DATA_DIR}")
if(EXISTS "${TRIGRASP_DATA_DIR}/meshes")
  doctest_discover_tests(trigrasp_data_tests TEST_PREFIX "data: ")
else()
  message(WARNING "TRIGRASP_DATA_DIR='${TRIGRASP_DATA_DIR}' has no meshes/: the data tests are DISABLED. "
    "Put the shared data beside the repository or pass -DTRIGRASP_DATA_DIR=<shared/data>.")
  add_test(NAME data.missing COMMAND trigrasp_data_tests)
  set_tests_properties(data.missing PROPERTIES DISABLED TRUE)
endif()

# A type that is not a cloud must fail to compile with a message naming what to specialise.
add_executable(trigrasp_compile_fail_not_a_cloud EXCLUDE_FROM_ALL compile_fail/not_a_cloud.cpp)
target_link_libraries(trigrasp_compile_fail_not_a_cloud PRIVATE trigrasp::trigrasp)
add_test(NAME compile_fail.not_a_cloud
  COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target trigrasp_compile_fail_not_a_cloud)
set_tests_properties(compile_fail.not_a_cloud PROPERTIES
  PASS_REGULAR_EXPRESSION "Specialise trigrasp::cloud_traits<YourCloud>")

add_executable(trigrasp_compile_fail_not_a_hand EXCLUDE_FROM_ALL compile_fail/not_a_hand.cpp)
target_link_libraries(trigrasp_compile_fail_not_a_hand PRIVATE trigrasp::ik)
add_test(NAME compile_fail.not_a_hand
  COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target trigrasp_compile_fail_not_a_hand)
set_tests_properties(compile_fail.not_a_hand PROPERTIES PASS_REGULAR_EXPRESSION "this type is not a hand model")

add_executable(trigrasp_compile_fail_not_a_searcher EXCLUDE_FROM_ALL compile_fail/not_a_searcher.cpp)
target_link_libraries(trigrasp_compile_fail_not_a_searcher PRIVATE trigrasp::ik)
add_test(NAME compile_fail.not_a_searcher
  COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target trigrasp_compile_fail_not_a_searcher)
set_tests_properties(compile_fail.not_a_searcher PROPERTIES PASS_REGULAR_EXPRESSION "this type is not a triplet searcher")

# The planner through clang's eyes, where clang is installed: clang rejects some lines GCC takes.
find_program(TRIGRASP_CLANGXX clang++)
if(TRIGRASP_CLANGXX)
  get_target_property(_eigen_includes Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
  get_target_property(_nlopt_includes NLopt::nlopt INTERFACE_INCLUDE_DIRECTORIES)
  set(_clang_includes)
  foreach(dir IN LISTS _eigen_includes _nlopt_includes)
    if(dir AND NOT dir STREQUAL "/usr/include")  # -isystem /usr/include hides libstdc++'s include_next
      list(APPEND _clang_includes -isystem ${dir})
    endif()
  endforeach()
  add_test(NAME clang.planner_compiles
    COMMAND ${TRIGRASP_CLANGXX} -std=c++20 -fsyntax-only -Wall -Wextra -Wpedantic -Werror -I${PROJECT_SOURCE_DIR}/include
      ${_clang_includes} ${CMAKE_CURRENT_SOURCE_DIR}/clang/planner.cpp)
else()
  message(STATUS "clang++ not found: the clang.planner_compiles test is not run")
endif()

# Install into a temporary prefix, then build and run a small consumer with find_package.
add_test(NAME package.install_and_consume
  COMMAND ${CMAKE_COMMAND}
    -DTRIGRASP_BUILD_DIR=${CMAKE_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_test
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    -DGENERATOR=${CMAKE_GENERATOR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)

# The command-line planner on the embedded object: JSON checked against its schema, SVG non-empty.
if(TARGET trigrasp-plan)
  add_test(NAME cli.plan_json_and_svg
    COMMAND ${CMAKE_COMMAND} -DPLANNER=$<TARGET_FILE:trigrasp-plan> -DWORK=${CMAKE_CURRENT_BINARY_DIR}
      -DSANITIZE=${TRIGRASP_SANITIZE} -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_plan_output.cmake)
  # Bad input and unwritable outputs: exit statuses and messages, never a crash or a lost file.
  add_test(NAME cli.bad_input
    COMMAND ${CMAKE_COMMAND} -DPLANNER=$<TARGET_FILE:trigrasp-plan> -DWORK=${CMAKE_CURRENT_BINARY_DIR}
      -DSANITIZE=${TRIGRASP_SANITIZE} -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_bad_input.cmake)
  # A hand and an arm from their URDFs, and the table fitted to a scene cloud (the shared data).
  if(TARGET trigrasp::urdf AND EXISTS "${TRIGRASP_DATA_DIR}/urdf")
    add_test(NAME cli.urdf_hand_and_table
      COMMAND ${CMAKE_COMMAND} -DPLANNER=$<TARGET_FILE:trigrasp-plan> -DWORK=${CMAKE_CURRENT_BINARY_DIR} -DDATA=${TRIGRASP_DATA_DIR}
        -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_urdf_hand.cmake)
  endif()
endif()

# The Python module (examples/python), when built: planned from Python and compared with the
# command line's JSON for the same cloud and seed.
if(TARGET trigrasp_python)
  add_test(NAME python.module COMMAND ${TRIGRASP_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_trigrasp.py -v)
  set_tests_properties(python.module PROPERTIES ENVIRONMENT
    "PYTHONPATH=$<TARGET_FILE_DIR:trigrasp_python>;TRIGRASP_PLAN=$<TARGET_FILE:trigrasp-plan>;TRIGRASP_DATA_DIR=${TRIGRASP_DATA_DIR}")
endif()

# IPOPT as the hand IK's local solver (trigrasp/ik/ipopt_solver.hpp), only where IPOPT is
# installed (Debian: coinor-libipopt-dev); trigrasp never requires it.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(TRIGRASP_IPOPT QUIET IMPORTED_TARGET ipopt)
endif()
if(TRIGRASP_IPOPT_FOUND)
  add_executable(trigrasp_ipopt_tests test_main.cpp test_ipopt.cpp)
  target_include_directories(trigrasp_ipopt_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_include_directories(trigrasp_ipopt_tests SYSTEM PRIVATE ${TRIGRASP_IPOPT_INCLUDE_DIRS})
  target_link_libraries(trigrasp_ipopt_tests PRIVATE trigrasp::trigrasp trigrasp::ik PkgConfig::TRIGRASP_IPOPT doctest::doctest
    trigrasp_project_options)
  doctest_discover_tests(trigrasp_ipopt_tests TEST_PREFIX "ipopt: ")
else()
  message(STATUS "IPOPT not found (coinor-libipopt-dev): the IpoptSolver test is not built")
endif()

# The planner built with -march=native, as users tuning for their machine build it: with AVX the
# Eigen members of solutions and grasps are over-aligned (see trigrasp/detail/sort.hpp).
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-march=native TRIGRASP_HAS_MARCH_NATIVE)
if(TRIGRASP_HAS_MARCH_NATIVE)
  add_executable(trigrasp_native_tests test_main.cpp test_native_build.cpp)
  target_link_libraries(trigrasp_native_tests PRIVATE trigrasp::trigrasp trigrasp::ik doctest::doctest trigrasp_project_options)
  # GCC 12's own AVX-512 intrinsic headers warn (falsely) about uninitialised values under Eigen.
  target_compile_options(trigrasp_native_tests PRIVATE -march=native -Wno-uninitialized -Wno-maybe-uninitialized)
  doctest_discover_tests(trigrasp_native_tests TEST_PREFIX "native: ")
endif()
