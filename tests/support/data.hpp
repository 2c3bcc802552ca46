// Test support: where the third-party data (../shared/data) is. Data tests live in their own
// executable, which CMake disables, with a warning, when the folder is missing.
#pragma once

#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>

namespace trigrasp::test {

inline std::string data_file(const std::string& relative) {
  const std::filesystem::path p = std::filesystem::path(TRIGRASP_TEST_DATA_DIR) / relative;
  if (!std::filesystem::exists(p)) {
    std::ostringstream msg;  // not std::string operator+: GCC 12 warns falsely on it (-Wrestrict)
    msg << "TEST DATA MISSING: " << p.string() << " (set -DTRIGRASP_DATA_DIR to the shared/data folder)";
    throw std::runtime_error(msg.str());
  }
  return p.string();
}

}  // namespace trigrasp::test
