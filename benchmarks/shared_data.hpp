// Benchmarks on the shared data: where the views are, loudly when they are missing.
#pragma once

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace trigrasp::bench {

/// The single views (`<data_dir>/views/*.pcd`), sorted; exits with status 2 and a message when
/// the folder is missing.
inline std::vector<std::filesystem::path> view_files(const std::string& data_dir) {
  const std::filesystem::path views = std::filesystem::path(data_dir) / "views";
  if (!std::filesystem::exists(views)) {
    std::fprintf(stderr, "DATA MISSING: %s (pass the shared/data folder as the first argument)\n", views.c_str());
    std::exit(2);
  }
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(views))
    if (e.path().extension() == ".pcd") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace trigrasp::bench
