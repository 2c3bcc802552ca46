#include <trigrasp/version.hpp>

#include <doctest/doctest.h>

#include <string>

TEST_CASE("the header's version is the CMake project's version") {
  CHECK(std::string(trigrasp::kVersion) == TRIGRASP_CMAKE_PROJECT_VERSION);
  CHECK(std::to_string(TRIGRASP_VERSION_MAJOR) + "." + std::to_string(TRIGRASP_VERSION_MINOR) + "." +
            std::to_string(TRIGRASP_VERSION_PATCH) ==
        TRIGRASP_CMAKE_PROJECT_VERSION);
}
