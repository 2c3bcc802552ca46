// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// Output that is written whole or not at all (POSIX). The bytes go to a new file beside the
// target, which is flushed to the disk and closed, each step checked, and only then renamed over
// the target: a full disk, a missing folder, a folder without write permission or a target that
// is a directory or a device is an error naming the path, and the target keeps its old content.
#pragma once

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace trigrasp::io {

namespace detail {
[[noreturn]] inline void output_error(const std::string& path, const std::string& what, int error = 0) {
  throw std::runtime_error("trigrasp::io: cannot write " + path + ": " + what +
                           (error ? std::string(": ") + std::strerror(error) : std::string()));
}
}  // namespace detail

/// Writes `bytes` to `path` atomically (see above). A new file gets the permissions 0666 less
/// the process's umask, a replaced one keeps its own; a symbolic link is written through (its
/// target is replaced). The temporary file is ".trigrasp-<pid>-<n>.tmp" in the target's folder,
/// removed on any failure. Throws std::runtime_error naming the path and the cause.
inline void write_file_atomically(const std::string& path, std::string_view bytes) {
  namespace fs = std::filesystem;
  if (path.empty()) detail::output_error(path, "empty path");
  std::error_code ec;
  const fs::file_status target = fs::status(path, ec);
  fs::path destination = path;
  if (fs::exists(target)) {
    if (fs::is_directory(target)) detail::output_error(path, "it is a directory");
    if (!fs::is_regular_file(target)) detail::output_error(path, "it is not a regular file (a device?)");
    if (fs::is_symlink(fs::symlink_status(path, ec))) destination = fs::canonical(path, ec);
    if (ec) detail::output_error(path, "cannot follow the symbolic link: " + ec.message());
  }
  struct ::stat existing {};
  const bool replacing = ::stat(destination.c_str(), &existing) == 0;
  const fs::path folder = destination.has_parent_path() ? destination.parent_path() : fs::path(".");
  static std::atomic<unsigned> counter{0};
  std::string temporary;
  int fd = -1;
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
    temporary = (folder / (".trigrasp-" + std::to_string(::getpid()) + "-" + std::to_string(counter.fetch_add(1)) + ".tmp")).string();
    fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST) detail::output_error(path, "cannot create a file in its folder", errno);
  }
  if (fd < 0) detail::output_error(path, "cannot find a free temporary name beside it");
  auto fail = [&](const std::string& what, int error) {
    if (fd >= 0) ::close(fd);
    ::unlink(temporary.c_str());
    detail::output_error(path, what, error);
  };
  std::size_t written = 0;
  while (written < bytes.size()) {
    const ::ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0)
      fail("write failed after " + std::to_string(written) + " of " + std::to_string(bytes.size()) + " bytes",
           n < 0 ? errno : ENOSPC);
    written += static_cast<std::size_t>(n);
  }
  if (replacing && ::fchmod(fd, existing.st_mode & 07777) != 0) fail("cannot give it the replaced file's permissions", errno);
  if (::fsync(fd) != 0) fail("flushing to the disk failed", errno);
  const int closed = ::close(fd);
  fd = -1;
  if (closed != 0) fail("closing failed", errno);
  if (std::rename(temporary.c_str(), destination.c_str()) != 0) fail("renaming the written file onto it failed", errno);
}

/// Writes `bytes` to standard output, flushed; throws std::runtime_error when that fails (a
/// closed pipe, /dev/full).
inline void write_standard_output(std::string_view bytes) {
  if ((!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), stdout) != bytes.size()) ||
      std::fflush(stdout) != 0)
    throw std::runtime_error(std::string("trigrasp::io: cannot write to standard output: ") + std::strerror(errno));
}

}  // namespace trigrasp::io
