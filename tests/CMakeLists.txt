find_package(doctest REQUIRED)
include(doctest)

# Unit tests: one executable, every doctest case registered with ctest on its own.
add_executable(trigrasp_tests
  test_main.cpp
  test_cloud.cpp
  test_normals.cpp
  test_sampling.cpp
  test_version.cpp)
target_link_libraries(trigrasp_tests PRIVATE trigrasp::trigrasp doctest::doctest trigrasp_project_options)
target_include_directories(trigrasp_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(trigrasp_tests PRIVATE
  TRIGRASP_CMAKE_PROJECT_VERSION="${PROJECT_VERSION}"
  TRIGRASP_TEST_DATA_DIR="${TRIGRASP_DATA_DIR}")
doctest_discover_tests(trigrasp_tests)

# A type that is not a cloud must fail to compile with a message naming what to specialise.
add_executable(trigrasp_compile_fail_not_a_cloud EXCLUDE_FROM_ALL compile_fail/not_a_cloud.cpp)
target_link_libraries(trigrasp_compile_fail_not_a_cloud PRIVATE trigrasp::trigrasp)
add_test(NAME compile_fail.not_a_cloud
  COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target trigrasp_compile_fail_not_a_cloud)
set_tests_properties(compile_fail.not_a_cloud PROPERTIES
  PASS_REGULAR_EXPRESSION "Specialise trigrasp::cloud_traits<YourCloud>")

# Install into a temporary prefix, then build and run a small consumer with find_package.
add_test(NAME package.install_and_consume
  COMMAND ${CMAKE_COMMAND}
    -DTRIGRASP_BUILD_DIR=${CMAKE_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_test
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    -DGENERATOR=${CMAKE_GENERATOR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
