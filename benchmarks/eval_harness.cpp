// The evaluation harness (issue: the method on real objects): every YCB mesh in
// <data>/meshes that has a shared view, placed in front of the iCub as its view 0 places it
// (<data>/views/<object>_v0.json), turned to --views headings, each seen with --seeds noise
// seeds by the single-view sensor; the planner plans on the view alone, and each grasp is judged
// on the complete mesh (trigrasp/eval/mesh_judge.hpp). Prints a Markdown table like the paper's
// Tables I and II, then the failures grouped by reason.
//
//   ./build/benchmarks/trigrasp_eval [data_dir] [--views 8] [--seeds 3] [--mu 0.6] [--objects apple,mug] [--clearance]
//                                    [--triplets K] [--area-fraction F] [--reserve R] [--mid-range-ik-starts]
//                                    [--start-samples N] [--require-clear] [--hidden] [--point-symmetry] [--budget S]
//                                    [--hand-budget S] [--candidates] [--random-triplets] [--normal-error E]
//                                    [--no-mirror-check]
//                                    [--min-possible-mirrors F] [--ik-starts N] [--min-passes N]
//                                    [--screening-starts N] [--screened-keep N] [--trials]
//                                    [--pad-fit-tolerance M] [--separation M]
//                                    [--arm-position-tolerance M] [--arm-orientation-tolerance R]
//                                    [--no-joint-hand-arm]
//                                    [--near-top] [--near-top-band M] [--near-top-weight W] [--max-intrusion M] [--max-below-table M]
//                                    [--mirror-outset M] [--pad-standoff S]
//                                    [--no-fallbacks] [--no-hidden] [--no-near-top] [--hand icub|barrett|robotiq]
//                                    [--corpus [N]] [--split tuning|validation|both] [--tuning-first SEED] [--tuning-seeds N]
//                                    [--families superquadric,bottle,...] [--no-real]
//
// --no-clearance turns off HandIkOptions::phalanx_clearance (phalanges kept a radius from the view
// completed by symmetry during the hand IK; on in PlanOptions); --triplets, --area-fraction and
// --reserve set the planner's triplets_per_shape (1), area_fraction (0.5) and
// reserve_triplets_per_shape (2: the next best triplets, solved when no grasp is clear and
// usable); --mid-range-ik-starts starts the hand IK's first pass from mid-range joints (the
// previous default) instead of sampled configurations, --start-samples sets how many are sampled
// (HandIkOptions::start_samples); --require-clear: the planner refuses the
// grasps it counts as going into the object (RankingOptions::require_clear), so they count as
// planner failures rather than penetrations. --hidden, --no-hidden: FallbackOptions::hidden_contacts (on: the
// mirrored back searched too when the seen side gives no clear grasp); --point-symmetry: the view
// completed by point reflection (PlanOptions::up zero) instead of the half turn about the
// vertical; --budget: the plan's time budget, seconds (1); --hand-budget: each triplet's hand IK
// budget, seconds (HandIkOptions::time_budget, 0.05). --candidates: every grasp the planner
// solved is judged, not only the best, and a second table says in how many trials some candidate
// passed (the most a better choice among them could reach); --random-triplets: uniformly drawn
// feasible triplets instead of the swarm's (HarnessOptions::random_triplets; with --reserve R,
// R + 1 per shape), to tell what the search costs choose from what the hand can take at all.
// --normal-error: CandidateSearchOptions::normal_error (0.08 rad; 0: fragile triplets rank as robust ones);
// --no-mirror-check, --min-possible-mirrors: CompletionOptions::check_mirrors (on) and
// min_possible_mirrors (0.8); --ik-starts, --min-passes, --screening-starts, --screened-keep: the
// hand IK's HandIkOptions of those names (3, 1, 2, 2), for trying more IK effort. --trials: a
// last table with every trial on its own line (its verdict, hidden contacts, intrusion, robust,
// force-closure margin, time).
// --separation: CandidateSearchOptions::keep_separation (0.02 m; 0: the plain best triplets);
// --arm-position-tolerance, --arm-orientation-tolerance: the arm's reach (ArmIkOptions: 0.002 m,
// 0.01 rad), for the planner and for the judge's "arm reaching the palm pose" alike.
// --no-joint-hand-arm: ArmStageOptions::joint_hand_arm (on).
// --near-top, --no-near-top, --near-top-band, --near-top-weight: FallbackOptions::near_top_search (on; when no
// grasp is clear, a last search favouring triplets near the view's top), near_top_band (0.015 m)
// and near_top_weight (10 per metre). --max-intrusion: RankingOptions::max_intrusion (0.0035 m: a
// grasp deeper into the planner's completed object counts as intruding); --max-below-table:
// RankingOptions::max_below_table (0.002 m below the table: not usable). --mirror-outset:
// CompletionOptions::mirror_outset (0.0025 m: mirrored contacts moved out along their normals).
// --pad-standoff:
// HandIkOptions::pad_standoff (0.001 m in PlanOptions; pads aimed that far off the contacts). --no-fallbacks:
// --reserve 0 --no-hidden --no-near-top (the first search's triplets only, then the edges').
//
// --corpus [N]: the standard run. The generated corpus (trigrasp/eval/corpus.hpp): N objects
// (default 20) of each of the ten families, for the tuning seeds and for the validation seeds, each
// seen at its own heading, the validation objects with --seeds noise seeds (3: 600 trials), the
// tuning objects with --tuning-seeds (1: 200 trials, so that the standard run takes under 10
// minutes on 2 cores); then the real shared
// objects as above. Prints one table per split, per family, and one for the real objects, per
// object. --split runs one split only; --tuning-first moves the tuning seeds (it refuses
// validation seeds: trigrasp::eval::SeedRange); --families restricts the families; --no-real
// skips the shared objects.
//
// Defaults: 6 objects x 8 headings x 3 seeds = 144 plans, about a minute on 2 cores.
#include "../tests/support/robotiq_3f.hpp"
#include "shared_data.hpp"

#include <trigrasp/eval/corpus.hpp>
#include <trigrasp/hand/barrett_hand.hpp>
#include <trigrasp/hand/urdf_hand.hpp>
#include <trigrasp/io/obj.hpp>

#include <algorithm>
#include <chrono>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

using namespace trigrasp;

namespace {

// The Robotiq 3-finger from its URDF (../shared/data/urdf) with its realistic joint limits, on a
// free-floating palm.
UrdfHand robotiq_hand(const std::string& data_dir) {
  return UrdfHand::from_file((std::filesystem::path(data_dir) / "urdf" / "robotiq-3f-gripper_articulated.urdf").string(),
                             test::robotiq_3f_options());
}

}  // namespace


int main(int argc, char** argv) {
  std::string data_dir = TRIGRASP_BENCH_DATA_DIR, only;
  eval::HarnessOptions options;
  bool list_trials = false;
  std::string hand = "icub";
  int corpus = 0;  // objects per family; 0: no corpus
  std::string split = "both";
  std::uint64_t tuning_first = 0;
  int tuning_seeds = 1;  // noise seeds per tuning object: the standard run fits in 10 minutes
  bool real = true;
  std::vector<eval::ObjectFamily> families(eval::kObjectFamilies.begin(), eval::kObjectFamilies.end());
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--hand") && i + 1 < argc) {
      hand = argv[++i];
      if (hand != "icub" && hand != "barrett" && hand != "robotiq") {
        std::fprintf(stderr, "--hand icub|barrett|robotiq\n");
        return 2;
      }
      continue;
    }
    if (!std::strcmp(argv[i], "--corpus")) {
      corpus = 20;
      if (i + 1 < argc && std::isdigit(static_cast<unsigned char>(argv[i + 1][0]))) corpus = std::atoi(argv[++i]);
      continue;
    }
    if (!std::strcmp(argv[i], "--split") && i + 1 < argc) {
      split = argv[++i];
      if (split != "tuning" && split != "validation" && split != "both") {
        std::fprintf(stderr, "--split tuning|validation|both\n");
        return 2;
      }
      continue;
    }
    if (!std::strcmp(argv[i], "--families") && i + 1 < argc) {
      families.clear();
      std::string list = argv[++i];
      for (std::size_t at = 0; at <= list.size();) {
        const std::size_t comma = std::min(list.find(',', at), list.size());
        const auto f = eval::family_from_string(list.substr(at, comma - at));
        if (!f) {
          std::fprintf(stderr, "--families: unknown family '%s'\n", list.substr(at, comma - at).c_str());
          return 2;
        }
        families.push_back(*f);
        at = comma + 1;
      }
      continue;
    }
    if (!std::strcmp(argv[i], "--no-real")) {
      real = false;
      continue;
    }
    if (!std::strcmp(argv[i], "--tuning-first") && i + 1 < argc) {
      tuning_first = std::strtoull(argv[++i], nullptr, 10);
      continue;
    }
    if (!std::strcmp(argv[i], "--tuning-seeds") && i + 1 < argc) {
      tuning_seeds = std::max(1, std::atoi(argv[++i]));
      continue;
    }
    if (!std::strcmp(argv[i], "--views") && i + 1 < argc) options.views = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--seeds") && i + 1 < argc) options.seeds = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--mu") && i + 1 < argc) options.mu = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--objects") && i + 1 < argc) only = std::string(",") + argv[++i] + ",";
    else if (!std::strcmp(argv[i], "--clearance")) options.plan.hand_ik.phalanx_clearance = true;  // the default
    else if (!std::strcmp(argv[i], "--no-clearance")) options.plan.hand_ik.phalanx_clearance = false;
    else if (!std::strcmp(argv[i], "--require-clear")) options.plan.ranking.require_clear = true;
    else if (!std::strcmp(argv[i], "--hidden")) options.plan.fallbacks.hidden_contacts = true;
    else if (!std::strcmp(argv[i], "--trials")) list_trials = true;
    else if (!std::strcmp(argv[i], "--pad-fit-tolerance") && i + 1 < argc) {
      const double t = std::atof(argv[++i]);
      if (t >= 0.0) options.plan.front_end.pad_fit_tolerance = t;
      else options.plan.front_end.pad_fit_tolerance.reset();
    }
    else if (!std::strcmp(argv[i], "--budget") && i + 1 < argc) options.plan.time_budget = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--hand-budget") && i + 1 < argc) options.plan.hand_ik.time_budget = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--candidates")) options.judge_candidates = true;
    else if (!std::strcmp(argv[i], "--ik-starts") && i + 1 < argc) options.plan.hand_ik.starts = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--min-passes") && i + 1 < argc) options.plan.hand_ik.min_passes = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--screening-starts") && i + 1 < argc) options.plan.hand_ik.screening_starts = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--screened-keep") && i + 1 < argc) options.plan.hand_ik.screened_keep = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--normal-error") && i + 1 < argc) options.plan.search.normal_error = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--no-mirror-check")) options.plan.completion.check_mirrors = false;
    else if (!std::strcmp(argv[i], "--min-possible-mirrors") && i + 1 < argc) options.plan.completion.min_possible_mirrors = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--random-triplets")) options.random_triplets = true;
    else if (!std::strcmp(argv[i], "--point-symmetry")) options.plan.up.reset();
    else if (!std::strcmp(argv[i], "--triplets") && i + 1 < argc) options.plan.search.triplets_per_shape = static_cast<std::size_t>(std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--area-fraction") && i + 1 < argc) options.plan.search.area_fraction = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--arm-position-tolerance") && i + 1 < argc) options.plan.arm.ik.position_tolerance = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--arm-orientation-tolerance") && i + 1 < argc) options.plan.arm.ik.orientation_tolerance = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--no-joint-hand-arm")) options.plan.arm.joint_hand_arm = false;
    else if (!std::strcmp(argv[i], "--separation") && i + 1 < argc) options.plan.search.keep_separation = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--max-curvature") && i + 1 < argc)
      options.plan.front_end.max_contact_curvature = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--near-top")) options.plan.fallbacks.near_top_search = true;
    else if (!std::strcmp(argv[i], "--pad-standoff") && i + 1 < argc)
      options.plan.hand_ik.pad_standoff = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--mirror-outset") && i + 1 < argc) options.plan.completion.mirror_outset = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--max-intrusion") && i + 1 < argc) options.plan.ranking.max_intrusion = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--max-below-table") && i + 1 < argc) options.plan.ranking.max_below_table = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--no-near-top")) options.plan.fallbacks.near_top_search = false;
    else if (!std::strcmp(argv[i], "--no-hidden")) options.plan.fallbacks.hidden_contacts = false;
    else if (!std::strcmp(argv[i], "--no-fallbacks")) options.plan.fallbacks.turn_off();
    else if (!std::strcmp(argv[i], "--near-top-band") && i + 1 < argc) options.plan.fallbacks.near_top_band = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--near-top-weight") && i + 1 < argc) options.plan.fallbacks.near_top_weight = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--reserve") && i + 1 < argc) options.plan.fallbacks.reserve_triplets_per_shape = static_cast<std::size_t>(std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--start-samples") && i + 1 < argc) options.plan.hand_ik.start_samples = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--mid-range-ik-starts")) {  // the hand IK's previous first pass
      options.plan.hand_ik.start_samples = 0;
      options.plan.hand_ik.screening_starts = 1;
      options.plan.hand_ik.screening_evaluations = 25;
    }
    else if (!std::strncmp(argv[i], "--", 2)) {
      // A removed flag (--hand-arm-rounds, --no-defer, --mirror-from-seen) or a typo would
      // otherwise be taken for the data folder, and the run would quietly use the defaults.
      std::fprintf(stderr, "unknown flag %s, or its value missing (the flags are listed at the top of eval_harness.cpp)\n", argv[i]);
      return 2;
    }
    else data_dir = argv[i];
  }
  // The generated corpus, with the hand chosen.
  auto run_corpus = [&](const eval::SeedRange& range, const eval::HarnessOptions& options) {
    if (hand == "barrett")
      return eval::evaluate_corpus(range, std::make_tuple(Manipulator<BarrettHand, NoArm>{"barrett", BarrettHand{}, {}, Eigen::Isometry3d::Identity()}),
                                   options, families);
    if (hand == "robotiq")
      return eval::evaluate_corpus(range, std::make_tuple(Manipulator<UrdfHand, NoArm>{"robotiq", robotiq_hand(data_dir), {}, Eigen::Isometry3d::Identity()}),
                                   options, families);
    return eval::evaluate_corpus(range, icub_manipulators(), options, families);
  };
  std::string corpus_report;
  if (corpus > 0) {
    try {
      std::vector<eval::SeedRange> ranges;
      if (split != "validation") ranges.emplace_back(eval::Split::tuning, tuning_first, static_cast<std::uint64_t>(corpus));
      if (split != "tuning") ranges.push_back(eval::SeedRange::validation(static_cast<std::uint64_t>(corpus)));
      for (const auto& range : ranges) {
        eval::HarnessOptions split_options = options;
        if (range.split() == eval::Split::tuning) split_options.seeds = tuning_seeds;
        const auto t0 = std::chrono::steady_clock::now();
        const std::vector<eval::Trial> trials = run_corpus(range, split_options);
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        char head[256];
        std::snprintf(head, sizeof head, "## Generated objects, %s split (seeds %llu to %llu of each family, %d noise seeds; %.0f s)\n\n",
                      eval::to_string(range.split()), static_cast<unsigned long long>(range[0]),
                      static_cast<unsigned long long>(range[range.count() - 1]), split_options.seeds, seconds);
        corpus_report += head + eval::family_table(trials) + "\nFailures:\n" + eval::failure_summary(trials) + "\n";
        if (list_trials) corpus_report += "Every trial:\n\n" + eval::trial_table(trials) + "\n";
        if (split_options.judge_candidates)
          corpus_report += "Every usable grasp the planner solved, judged on the mesh:\n\n" + eval::candidate_table(trials) + "\n";
        std::fprintf(stderr, "%s split: %zu trials in %.0f s\n", eval::to_string(range.split()), trials.size(), seconds);
      }
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return 2;
    }
  }
  std::vector<eval::Trial> all;
  for (const auto& pcd : real ? bench::view_files(data_dir) : std::vector<std::filesystem::path>{}) {
    const std::string stem = pcd.stem().string();
    if (stem.size() < 3 || stem.substr(stem.size() - 3) != "_v0") continue;
    const std::string object = stem.substr(0, stem.size() - 3);
    if (!only.empty() && only.find("," + object + ",") == std::string::npos) continue;
    const eval::ViewPlacement placement = eval::read_view_placement((pcd.parent_path() / (stem + ".json")).string());
    const io::TriangleMesh mesh = io::read_obj((std::filesystem::path(data_dir) / placement.mesh).string());
    std::vector<eval::Trial> trials;
    if (hand == "barrett")
      trials = eval::evaluate_object(object, mesh.vertices, mesh.triangles, placement.mesh_to_root,
                                     std::make_tuple(Manipulator<BarrettHand, NoArm>{"barrett", BarrettHand{}, {}, Eigen::Isometry3d::Identity()}), options);
    else if (hand == "robotiq")
      trials = eval::evaluate_object(object, mesh.vertices, mesh.triangles, placement.mesh_to_root,
                                     std::make_tuple(Manipulator<UrdfHand, NoArm>{"robotiq", robotiq_hand(data_dir), {}, Eigen::Isometry3d::Identity()}),
                                     options);
    else
      trials = eval::evaluate_object(object, mesh.vertices, mesh.triangles, placement.mesh_to_root, icub_manipulators(), options);
    std::fprintf(stderr, "%s: %zu trials\n", object.c_str(), trials.size());
    all.insert(all.end(), trials.begin(), trials.end());
  }
  const char* hands = hand == "barrett"   ? "Barrett BH8-280 on a free-floating palm"
                      : hand == "robotiq" ? "Robotiq 3-finger (URDF) on a free-floating palm"
                                          : "iCub (both hands and arms)";
  std::printf("Judged on the complete meshes and the table: %d noise seeds per view%s, mu %.2f, %s, phalanx clearance %s\n\n", options.seeds,
              real ? (", " + std::to_string(options.views) + " headings per shared object").c_str() : "", options.mu, hands,
              options.plan.hand_ik.phalanx_clearance ? "on" : "off");
  std::printf("%s", corpus_report.c_str());
  if (!real) return 0;
  if (corpus > 0) std::printf("## The shared objects (%s)\n\n", data_dir.c_str());
  std::printf("%s\nFailures:\n%s", eval::markdown_table(all).c_str(), eval::failure_summary(all).c_str());
  // With the corpus, the shared objects in the corpus's format too (failures by kind, 95th percentile).
  if (corpus > 0) std::printf("\n%s", eval::family_table(all).c_str());
  if (list_trials) std::printf("\nEvery trial:\n\n%s", eval::trial_table(all).c_str());
  if (options.judge_candidates) std::printf("\nEvery usable grasp the planner solved, judged on the mesh:\n\n%s", eval::candidate_table(all).c_str());
}
