// Bad input, as a careless or hostile user gives it (issue: "Bad input never crashes, output is
// never silently lost, and the same seed gives the same grasp on a busy machine"). One case per
// numbered report, each failing on the code before the fix: crafted PCD headers whose sizes wrap
// round, over-long data, outputs that cannot be written, a thread pool that cannot start its
// threads, a budget that must hold in the front end, CLI numbers, float overflow, results that
// must not depend on the machine's load, and the minor cases (directories, devices, extensions,
// the reason for a tiny cloud). The CLI's own exit codes are checked in tests/cli/check_bad_input.cmake.
#include <doctest/doctest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <trigrasp/detail/parallel.hpp>
#include <trigrasp/report/json.hpp>
#include <trigrasp/io/output_file.hpp>
#include <trigrasp/io/read_cloud.hpp>
#include <trigrasp/pipeline.hpp>
#include <trigrasp/sensor/single_view.hpp>
#include <vector>

#include "plan_cli.hpp"
#include "support/sanitized.hpp"
#include "support/untimed.hpp"

namespace fs = std::filesystem;
using trigrasp::io::CloudFile;
using trigrasp::io::PcdEncoding;

namespace {

// The runtime_error's message, or "" when the call did not throw one (any other exception,
// std::bad_alloc included, escapes and fails the test).
template <class F>
std::string runtime_error_of(F&& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

std::string pcd_header(std::size_t fields, const std::string& size, const std::string& count, const std::string& width,
                       const std::string& height, const std::string& data) {
  std::string h = "VERSION 0.7\nFIELDS x y z";
  for (std::size_t i = 3; i < fields; ++i) h += " f" + std::to_string(i);
  h += "\nSIZE";
  for (std::size_t i = 0; i < fields; ++i) h += " " + size;
  h += "\nTYPE";
  for (std::size_t i = 0; i < fields; ++i) h += " F";
  h += "\nCOUNT";
  for (std::size_t i = 0; i < fields; ++i) h += " " + count;
  h += "\nWIDTH " + width + "\nHEIGHT " + height + "\nDATA " + data + "\n";
  return h;
}

CloudFile grid_cloud(std::size_t n) {
  CloudFile c;
  for (std::size_t i = 0; i < n; ++i) c.points.emplace_back(0.001f * float(i % 100), 0.001f * float(i / 100), 0.5f);
  return c;
}

std::string replace_once(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  REQUIRE(at != std::string::npos);
  return s.replace(at, from.size(), to);
}

struct ScratchDir {
  fs::path path;
  ScratchDir() : path(fs::temp_directory_path() / ("trigrasp_bad_input_" + std::to_string(::getpid()))) {
    fs::create_directories(path);
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

trigrasp::cli::PlanCommand parse(std::vector<std::string> args) { return trigrasp::cli::parse_plan_arguments(args); }

std::string usage_error_of(std::vector<std::string> args) {
  try {
    (void)parse(std::move(args));
  } catch (const trigrasp::cli::UsageError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("bad input 1: a PCD header whose sizes wrap round 64 bits is refused, not read out of bounds") {
  // The report's file: 8,192 fields of COUNT 1048576 SIZE 8 and 2^28 points: the data size
  // (points x record) is 2^64, which wrapped to 0.
  const std::string crafted = pcd_header(8192, "8", "1048576", "268435456", "1", "binary");
  const std::string e1 = runtime_error_of([&] { (void)trigrasp::io::parse_pcd(crafted, "o.pcd"); });
  CHECK(e1.find("overflows") != std::string::npos);
  CHECK(e1.find("o.pcd") != std::string::npos);
  // 128 fields and 2^34 points: a size too large to allocate, refused before any allocation.
  const std::string e2 = runtime_error_of(
      [&] { (void)trigrasp::io::parse_pcd(pcd_header(128, "8", "1048576", "17179869184", "1", "binary") + "junk"); });
  CHECK(e2.find("overflows") != std::string::npos);  // 128 x 2^20 x 8 bytes x 2^34 points = 2^64
  // WIDTH x HEIGHT = 2^64 wrapped to 0 points, and the reader accepted an empty cloud.
  const std::string e3 = runtime_error_of(
      [&] { (void)trigrasp::io::parse_pcd(pcd_header(3, "4", "1", "4294967296", "4294967296", "ascii")); });
  CHECK(e3.find("WIDTH x HEIGHT") != std::string::npos);
  // The same counts in ASCII, where the values' reserve multiplied them.
  CHECK_FALSE(runtime_error_of([&] {
                (void)trigrasp::io::parse_pcd(pcd_header(8192, "8", "1048576", "268435456", "1", "ascii") + "1 2 3\n");
              }).empty());
}

TEST_CASE("bad input 2: binary PCD data longer or shorter than the header says is refused") {
  const CloudFile cloud = grid_cloud(11860);
  const std::string binary = trigrasp::io::format_pcd(cloud, PcdEncoding::Binary);
  REQUIRE(trigrasp::io::parse_pcd(binary).points.size() == 11860);
  const std::string lying =
      replace_once(replace_once(binary, "WIDTH 11860", "WIDTH 3000"), "POINTS 11860", "POINTS 3000");
  CHECK(runtime_error_of([&] { (void)trigrasp::io::parse_pcd(lying); }).find("over-long") != std::string::npos);
  CHECK(runtime_error_of([&] {
          (void)trigrasp::io::parse_pcd(binary.substr(0, binary.size() - 1));
        }).find("truncated") != std::string::npos);
  // binary_compressed with bytes after the compressed block.
  const std::string compressed = trigrasp::io::format_pcd(cloud, PcdEncoding::BinaryCompressed);
  REQUIRE(trigrasp::io::parse_pcd(compressed).points.size() == 11860);
  CHECK(runtime_error_of([&] {
          (void)trigrasp::io::parse_pcd(compressed + std::string(100, 'x'));
        }).find("over-long") != std::string::npos);
  // The report's file: POINTS 3000 over 11,860 points' compressed data.
  const std::string lying_compressed =
      replace_once(replace_once(compressed, "WIDTH 11860", "WIDTH 3000"), "POINTS 11860", "POINTS 3000");
  CHECK_FALSE(runtime_error_of([&] { (void)trigrasp::io::parse_pcd(lying_compressed); }).empty());
  // A compressed block whose size words claim 40 times its length (within what LZF could
  // reach) while its stream expands to less: refused before the output is allocated.
  {
    const std::string tag = "DATA binary_compressed\n";
    const std::size_t at = compressed.find(tag) + tag.size();
    std::uint32_t words[2];
    std::memcpy(words, compressed.data() + at, 8);
    const std::uint32_t points = 40 * words[0] / 12;
    const std::string header =
        replace_once(replace_once(compressed.substr(0, at), "WIDTH 11860", "WIDTH " + std::to_string(points)),
                     "POINTS 11860", "POINTS " + std::to_string(points));
    std::string body = compressed.substr(at);
    words[1] = points * 12;
    std::memcpy(body.data() + 4, &words[1], 4);
    const std::string e = runtime_error_of([&] { (void)trigrasp::io::parse_pcd(header + body); });
    CHECK(e.find("do not expand") != std::string::npos);
  }
  // Zero padding after the block, as PCL leaves it (../shared/data/clouds/milk.pcd has 3,913 bytes).
  CHECK(trigrasp::io::parse_pcd(compressed + std::string(100, '\0')).points.size() == 11860);
  // An ASCII body under DATA binary: said to be text, not "too sparse" later on.
  const std::string ascii = trigrasp::io::format_pcd(cloud, PcdEncoding::Ascii);
  const std::string mislabelled = replace_once(ascii, "DATA ascii", "DATA binary");
  CHECK(runtime_error_of([&] { (void)trigrasp::io::parse_pcd(mislabelled); }).find("DATA ascii") != std::string::npos);
  // ... even when the text is exactly as long as 3 points' binary records (3 x 12 bytes).
  const std::string exact = pcd_header(3, "4", "1", "3", "1", "binary") + "0.1 0.2 0.3\n0.2 0.3 0.4\n0.3 0.4 0.5\n";
  CHECK(runtime_error_of([&] { (void)trigrasp::io::parse_pcd(exact); }).find("DATA ascii") != std::string::npos);
}

TEST_CASE("bad input 3: an output that cannot be written whole is an error, and the target keeps its content") {
  ScratchDir dir;
  const std::string good = (dir.path / "a.json").string();
  trigrasp::io::write_file_atomically(good, "first");
  CHECK(slurp(good) == "first");
  trigrasp::io::write_file_atomically(good, "second");
  CHECK(slurp(good) == "second");
  CHECK(runtime_error_of([&] {
          trigrasp::io::write_file_atomically("/nonexistent/a.json", "x");
        }).find("/nonexistent/a.json") != std::string::npos);
  CHECK(runtime_error_of([&] { trigrasp::io::write_file_atomically(dir.path.string(), "x"); }).find("directory") !=
        std::string::npos);
  CHECK(runtime_error_of([&] { trigrasp::io::write_file_atomically("/dev/full", "x"); }).find("/dev/full") !=
        std::string::npos);
  // A full disk: the file-size limit makes write() fail as ENOSPC would, part way through.
  std::signal(SIGXFSZ, SIG_IGN);
  rlimit old{};
  REQUIRE(getrlimit(RLIMIT_FSIZE, &old) == 0);
  rlimit small = old;
  small.rlim_cur = 4096;
  REQUIRE(setrlimit(RLIMIT_FSIZE, &small) == 0);
  const std::string e = runtime_error_of([&] { trigrasp::io::write_file_atomically(good, std::string(402585, 'x')); });
  REQUIRE(setrlimit(RLIMIT_FSIZE, &old) == 0);
  CHECK(e.find("write failed") != std::string::npos);
  CHECK(slurp(good) == "second");  // the old content, not 4,096 bytes of the new
  std::size_t files = 0;
  for (const auto& entry : fs::directory_iterator(dir.path)) files += entry.is_regular_file();
  CHECK(files == 1);  // no temporary file left behind
  // A replaced file keeps its permissions; a symbolic link is written through, and stays a link.
  fs::permissions(good, fs::perms::owner_read | fs::perms::owner_write);
  trigrasp::io::write_file_atomically(good, "third");
  CHECK(fs::status(good).permissions() == (fs::perms::owner_read | fs::perms::owner_write));
  fs::create_symlink(good, dir.path / "link.json");
  trigrasp::io::write_file_atomically((dir.path / "link.json").string(), "fourth");
  CHECK(fs::is_symlink(dir.path / "link.json"));
  CHECK(slurp(good) == "fourth");
  if (::geteuid() != 0) {  // root writes into any folder
    fs::create_directories(dir.path / "locked");
    fs::permissions(dir.path / "locked", fs::perms::owner_read | fs::perms::owner_exec);
    CHECK_FALSE(runtime_error_of([&] {
                  trigrasp::io::write_file_atomically((dir.path / "locked" / "a.json").string(), "x");
                }).empty());
    fs::permissions(dir.path / "locked", fs::perms::owner_all);
  }
}

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kAddressSanitizer = true;
#else
constexpr bool kAddressSanitizer = false;
#endif
#else
constexpr bool kAddressSanitizer = false;
#endif

TEST_CASE(
    "bad input 5: threads that cannot start leave the work to those that did (a child with little address space)") {
  // The report: 200 threads' stacks in 800 MB of address space ended in std::terminate. A forked
  // child limits its address space so that most of 256 threads cannot start, runs the pool and
  // exits 0 only when every index ran once. AddressSanitizer reserves terabytes of address space,
  // so the limit cannot be used there.
  if (kAddressSanitizer) return;
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    rlimit limit{};
    ::getrlimit(RLIMIT_AS, &limit);
    limit.rlim_cur = 512UL << 20;  // 512 MB: room for the process and a few dozen 8 MB stacks, not 256
    if (::setrlimit(RLIMIT_AS, &limit) != 0) ::_exit(10);
    std::vector<std::atomic<int>> visits(1000);
    try {
      trigrasp::detail::parallel_for_each_index(visits.size(), 256, [&](std::size_t i) { ++visits[i]; });
    } catch (...) {
      ::_exit(11);
    }
    for (const auto& v : visits) {
      if (v.load() != 1) ::_exit(12);
    }
    ::_exit(0);
  }
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);
  CHECK(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
}

TEST_CASE(
    "bad input 5: the thread pool joins every thread, degrades when threads cannot start, and gives the same per-index "
    "results") {
  // Far more threads than the machine has, clamped; the work and its results are the same.
  for (const unsigned threads : {1U, 3U, 64U, 100000U}) {
    std::vector<int> visits(1000, 0);
    trigrasp::detail::parallel_for_each_index(visits.size(), threads, [&](std::size_t i) { ++visits[i]; });
    CHECK(std::count(visits.begin(), visits.end(), 1) == 1000);
    std::vector<int> chunk_of(1000, -1);
    std::atomic<int> chunks{0};
    trigrasp::detail::parallel_for_chunks(chunk_of.size(), threads, [&](std::size_t b, std::size_t e) {
      const int c = chunks++;
      for (std::size_t i = b; i < e; ++i) chunk_of[i] = c;
    });
    CHECK(std::count(chunk_of.begin(), chunk_of.end(), -1) == 0);
    // Chunks of ceil(n / t) indices for t = min(threads, kMaxThreads, n): fixed by the request,
    // not by how many threads started.
    const std::size_t t = std::min<std::size_t>({threads, trigrasp::detail::kMaxThreads, 1000});
    const std::size_t size = (1000 + t - 1) / t;
    CHECK(chunks.load() == static_cast<int>((1000 + size - 1) / size));
  }
  // An exception: every thread ends, the lowest index's exception is rethrown.
  std::atomic<int> done{0};
  try {
    trigrasp::detail::parallel_for_each_index(64, 4, [&](std::size_t i) {
      ++done;
      if (i == 5 || i == 40) throw std::runtime_error("index " + std::to_string(i));
    });
    FAIL("no exception");
  } catch (const std::runtime_error& e) {
    CHECK(std::string(e.what()) == "index 5");
  }
  CHECK(done.load() >= 6);
  CHECK(trigrasp::detail::resolve_threads(4294967295U) == trigrasp::detail::kMaxThreads);
  trigrasp::PlanOptions o;
  o.threads = 4294967295U;
  CHECK_THROWS_AS(o.validate(), std::invalid_argument);
}

TEST_CASE(
    "bad input 6: the front end stops at the plan's deadline (a fine leaf and a wide normal radius on a dense cloud)") {
  // 200,000 points on a 10 cm patch: with a 0.1 m normal radius every neighbourhood holds all of
  // them, so the normals at thousands of sampled points take seconds on any machine.
  std::vector<Eigen::Vector3f> cloud;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-0.05f, 0.05f);
  for (int i = 0; i < 200000; ++i) cloud.emplace_back(-0.3f + 0.2f * u(rng), u(rng), -0.05f + u(rng));
  trigrasp::PlanOptions o;
  o.viewpoint = Eigen::Vector3d::Zero();
  o.front_end.voxel_leaf = 0.002;
  o.front_end.normal_radius = 0.1;
  o.time_budget = 0.05;
  o.front_end.points_per_second.reset();  // every point, as the report's million-point cloud
  const auto t0 = std::chrono::steady_clock::now();
  const trigrasp::PlanResult r = trigrasp::plan(cloud, o);
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  CAPTURE(r.reason);
  CHECK_FALSE(r.found());
  CHECK(r.deadline_hit);
  CHECK((r.failed_stage == trigrasp::PlanStage::Normals || r.failed_stage == trigrasp::PlanStage::Sampling));
  CHECK(r.reason.find("time budget") != std::string::npos);
  // Without the normals' own deadline this cloud takes seconds; the bound leaves room for a
  // slow sanitizer build.
  CHECK(elapsed < o.time_budget + 1.0);
  // The deadline as a NormalOptions field: already past, nothing is computed.
  const trigrasp::KdTree tree(cloud);
  trigrasp::NormalOptions no;
  no.not_after = std::chrono::steady_clock::now();
  const std::vector<trigrasp::PointIndex> at{0, 1, 2, 3};
  const trigrasp::Normals n = trigrasp::estimate_normals(tree, std::span<const trigrasp::PointIndex>(at), no);
  CHECK(n.not_computed_count == 4);
  CHECK(n.valid_count == 0);
}

TEST_CASE("bad input 7: the CLI's numbers are parsed strictly, with the option's name") {
  for (const char* bad : {"-1", "nan", "2.5", "1e30", "", "+3", "0x10", "18446744073709551616"}) {
    CAPTURE(bad);
    CHECK(usage_error_of({"--seed", bad}).find("--seed") != std::string::npos);
  }
  CHECK(parse({"--seed", "18446744073709551615"}).options.seed == 18446744073709551615ULL);
  for (const char* bad : {"-1", "nan", "inf", "0", "1.5", "101"}) {
    CAPTURE(bad);
    CHECK(usage_error_of({"--triplets", bad}).find("--triplets") != std::string::npos);
  }
  CHECK(usage_error_of({"--threads", "-1"}).find("--threads") != std::string::npos);
  CHECK(usage_error_of({"--threads", "4294967295"}).find("--threads") != std::string::npos);
  for (const char* bad : {"nan", "inf", "-inf", "0", "-1", "1e400", "1s"}) {
    CAPTURE(bad);
    CHECK(usage_error_of({"--budget", bad}).find("--budget") != std::string::npos);
  }
  CHECK(usage_error_of({"--mu", "nan"}).find("--mu") != std::string::npos);
  CHECK(usage_error_of({"--budget", "+-1"}).find("--budget") != std::string::npos);
  CHECK(parse({"--budget", "+2.5"}).options.time_budget == 2.5);
  CHECK(usage_error_of({"--leaf"}).find("needs a value") != std::string::npos);
  CHECK(usage_error_of({"--cloud-to-root", "0", "0", "0", "0", "0", "0", "0"}).find("quaternion is zero") !=
        std::string::npos);
  CHECK(usage_error_of({"--crop", "1", "0", "0", "1", "0", "1"}).find("inverted along x") != std::string::npos);
  CHECK(usage_error_of({"--up", "0", "0", "2"}).find("--up") != std::string::npos);
  CHECK(usage_error_of({"--normal-error", "0.7"}).find("normal_error") !=
        std::string::npos);  // PlanOptions::validate, mu 0.6
  // What parses, parses to the value.
  const auto c = parse(
      {"cloud.pcd", "--seed", "7", "--budget", "0.25", "--threads", "2", "--crop", "-1", "1", "-2", "2", "0", "0"});
  CHECK(c.input == "cloud.pcd");
  CHECK(c.options.seed == 7);
  CHECK(c.options.time_budget == 0.25);
  CHECK(c.options.threads == 2);
  REQUIRE(c.crop.has_value());
  CHECK(c.crop->contains(Eigen::Vector3d(0.5, 1.5, 0.0)));
}

TEST_CASE("bad input 8: coordinates finite as doubles but infinite as floats count as non-finite") {
  const std::string pcd =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\nDATA ascii\n"
      "0.1 0.2 0.3\n1e39 0 0\n0 -1e39 0\n";
  const CloudFile p = trigrasp::io::parse_pcd(pcd);
  CHECK(p.points.size() == 1);
  CHECK(p.dropped_non_finite == 2);
  const CloudFile x = trigrasp::io::parse_xyz("0.1 0.2 0.3\n1e39 0 0\n");
  CHECK(x.points.size() == 1);
  CHECK(x.dropped_non_finite == 1);
  const CloudFile y = trigrasp::io::parse_ply(
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty double x\nproperty double y\n"
      "property double z\nend_header\n0 0 0\n0 0 3e38\n");
  CHECK(y.points.size() == 2);  // 3e38 is a finite float
  const CloudFile z = trigrasp::io::parse_ply(
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty double x\nproperty double y\n"
      "property double z\nend_header\n0 0 0\n0 0 4e38\n");
  CHECK(z.points.size() == 1);
  CHECK(z.dropped_non_finite == 1);
}

namespace {
// SLSQP, 5 ms slower per local solve: as a loaded machine makes it. The hand IK solves each
// triplet with tens of local solves, so a 50 ms wall-clock limit per triplet cut it short.
struct SlowSolver {
  template <class Problem>
  trigrasp::LocalSolveOutcome operator()(Problem& problem, std::vector<double>& x, const std::vector<double>& lower,
                                         const std::vector<double>& upper,
                                         const trigrasp::LocalSolveLimits& limits) const {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    return trigrasp::SlsqpSolver{}(problem, x, lower, upper, limits);
  }
};
}  // namespace

TEST_CASE("bad input 9: a slower machine gives the hand IK the same answer, since its default limits are counted") {
  const auto view = trigrasp::sensor::default_object_view(1);
  trigrasp::PlanOptions o;
  o.viewpoint = trigrasp::sensor::default_object_camera().position;
  o.time_budget = 30.0;                // a busy machine must not cut the plan that gives the triplet
  std::vector<Eigen::Vector3f> cloud;  // as trigrasp-plan reads it
  for (const auto& p : view.points) cloud.push_back(p.cast<float>());
  const trigrasp::PlanResult planned = trigrasp::plan(cloud, o);
  CAPTURE(planned.reason);
  REQUIRE(planned.found());
  trigrasp::Triplet triplet;
  for (std::size_t f = 0; f < 3; ++f) triplet[f] = planned.grasps.front().contacts[f];
  const trigrasp::sensor::Cylinder can = trigrasp::sensor::default_object();
  const double r = can.radius, half = 0.5 * can.height;
  trigrasp::Ellipsoid object;  // the can's, upright
  object.centre = can.base + half * can.axis;
  object.inverse_shape = Eigen::Vector3d(1 / (r * r), 1 / (r * r), 1 / (half * half)).asDiagonal();
  const trigrasp::HandIkOptions defaults;
  const trigrasp::HandIk<trigrasp::IcubRightHand> fast;
  const trigrasp::HandIk<trigrasp::IcubRightHand, SlowSolver> slow;
  const auto a = fast.solve_all(triplet, object, defaults.time_budget);
  const auto b = slow.solve_all(triplet, object, defaults.time_budget);
  REQUIRE(a.size() == b.size());
  CHECK(b.front().starts_run >= 6);  // 6 x 5 ms of sleep alone, with the solves more than the old 50 ms
  for (std::size_t k = 0; k < a.size(); ++k) {
    CHECK_FALSE(b[k].deadline_hit);
    CHECK(a[k].success() == b[k].success());
    CHECK(a[k].cost == b[k].cost);
    CHECK(a[k].joints == b[k].joints);
  }
}

// Skipped under the sanitizers: its subject is the machine's load, and there the plan beside
// the busy threads took two minutes.
TEST_CASE("bad input 9: the same seed gives the same grasps beside busy threads" * doctest::skip(trigrasp::test::kSanitized)) {
  // Counted effort limits, not timed ones: the hand IK used to stop each triplet at 50 ms of
  // wall clock, so that a loaded machine changed the answer with deadline_hit false.
  const auto view = trigrasp::sensor::default_object_view(1);
  trigrasp::PlanOptions o;
  o.viewpoint = trigrasp::sensor::default_object_camera().position;
  o.threads = 1;
  // Outer bounds that are never reached, the IK's own per-triplet ones included: a sanitizer build
  // beside the busy threads below runs many times slower than the 1 s defaults allow.
  trigrasp::test::lift_deadlines(o);
  o.hand_ik.phalanx_clearance = true;  // the slowest IK: the one a 50 ms limit cut
  o.fallbacks.reserve_triplets_per_shape = 2;
  const trigrasp::PlanResult idle = trigrasp::plan(view.points, o);
  REQUIRE_FALSE(idle.deadline_hit);
  std::atomic<bool> stop{false};
  std::vector<std::thread> busy;
  for (unsigned k = 0; k < 2 * std::max(1U, std::thread::hardware_concurrency()) + 2; ++k) {
    busy.emplace_back([&stop] {
      volatile double x = 1.0;
      while (!stop.load(std::memory_order_relaxed)) x = x * 1.0000001 + 1e-9;
    });
  }
  std::vector<trigrasp::PlanResult> loaded;
  for (int run = 0; run < 2; ++run) loaded.push_back(trigrasp::plan(view.points, o));
  stop = true;
  for (auto& t : busy) t.join();
  auto strip_times = [](std::string json) {  // the stage times differ, nothing else may
    const auto a = json.find("\"seconds\"");
    const auto b = json.find('}', a);
    return json.erase(a, b - a + 1);
  };
  const std::string expected = strip_times(trigrasp::io::to_json(idle));
  for (const auto& r : loaded) {
    CHECK_FALSE(r.deadline_hit);
    CHECK(strip_times(trigrasp::io::to_json(r)) == expected);
  }
}

TEST_CASE(
    "bad input 10: directories and devices are named errors, the format is told by content, and a tiny cloud "
    "(test_data_eval.cpp)") {
  ScratchDir dir;
  CHECK(runtime_error_of([&] {
          (void)trigrasp::io::read_cloud(dir.path.string());
        }).find(dir.path.string() + ": is a directory") != std::string::npos);
  CHECK(runtime_error_of([&] {
          (void)trigrasp::io::read_cloud("/dev/zero");
        }).find("/dev/zero: is not a regular file") != std::string::npos);
  CHECK(runtime_error_of([&] { (void)trigrasp::io::read_pcd("/dev/zero"); }).find("/dev/zero") != std::string::npos);
  CHECK(runtime_error_of([&] {
          (void)trigrasp::io::read_cloud((dir.path / "missing.pcd").string());
        }).find("missing.pcd") != std::string::npos);
  const CloudFile cloud = grid_cloud(50);
  const std::vector<std::pair<std::string, std::string>> files = {
      {"upper.PLY", trigrasp::io::format_ply(cloud)},
      {"pcd_as.txt", trigrasp::io::format_pcd(cloud, PcdEncoding::Ascii)},
      {"compressed.Pcd", trigrasp::io::format_pcd(cloud, PcdEncoding::BinaryCompressed)},
      {"no_extension", trigrasp::io::format_xyz(cloud)},
      {"ply_as.pcd", trigrasp::io::format_ply(cloud, trigrasp::io::PlyFormat::Ascii)}};
  for (const auto& [name, bytes] : files) {
    CAPTURE(name);
    std::ofstream(dir.path / name, std::ios::binary) << bytes;
    const CloudFile back = trigrasp::io::read_cloud((dir.path / name).string());
    CHECK(back.points.size() == 50);
  }
  CHECK(trigrasp::io::detect_cloud_format("# .PCD v0.7\nVERSION 0.7\n") == trigrasp::io::CloudFormat::Pcd);
  CHECK(trigrasp::io::detect_cloud_format("# x y z\n0 0 0\n") == trigrasp::io::CloudFormat::Xyz);
  // A cloud shrunk tenfold, whose reason must name pad misfits first: tests/test_data_eval.cpp
  // (the shared mug view: the synthetic can shrunk tenfold leaves only 2 sampled points).
}

TEST_CASE("bad input: a NaN clearance or table tolerance is refused, naming it") {
  for (const bool table : {false, true}) {
    trigrasp::PlanOptions o;
    (table ? o.ranking.max_below_table : o.ranking.max_intrusion) = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_WITH_AS(o.validate(), doctest::Contains(table ? "max_below_table" : "max_intrusion"), std::invalid_argument);
  }
}
