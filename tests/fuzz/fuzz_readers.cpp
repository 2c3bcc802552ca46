// libFuzzer target for the cloud and mesh readers: the first byte picks the reader (PCD, PLY,
// OBJ, XYZ by its value modulo 4, or, with bit 0x40 set, the format told by content as
// trigrasp-plan reads files), the rest is the file. Any input must give a CloudFile/TriangleMesh
// or a std::runtime_error; anything else (std::bad_alloc included: sizes must be checked against
// the file before allocating) escapes, aborts and is a finding, as are crashes, hangs,
// out-of-bounds reads and undefined behaviour.
// Build: cmake -DTRIGRASP_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++ (see tests/fuzz/README in CMakeLists).
#include <trigrasp/io/obj.hpp>
#include <trigrasp/io/pcd.hpp>
#include <trigrasp/io/ply.hpp>
#include <trigrasp/io/read_cloud.hpp>
#include <trigrasp/io/xyz.hpp>

#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::string_view bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  try {
    if (data[0] & 0x40) {
      (void)trigrasp::io::parse_cloud(bytes, "fuzz.cloud", {(data[0] & 0x4) != 0});
      return 0;
    }
    switch (data[0] % 4) {
      case 0: (void)trigrasp::io::parse_pcd(bytes, "fuzz.pcd"); break;
      case 1: (void)trigrasp::io::parse_ply(bytes, "fuzz.ply"); break;
      case 2: {
        std::istringstream in{std::string(bytes)};
        (void)trigrasp::io::parse_obj(in, "fuzz.obj");
        break;
      }
      default: (void)trigrasp::io::parse_xyz(bytes, {data[0] % 8 >= 4}, "fuzz.xyz"); break;
    }
  } catch (const std::runtime_error&) {
  }
  return 0;
}
