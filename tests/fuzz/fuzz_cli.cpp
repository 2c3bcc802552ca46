// libFuzzer target for trigrasp-plan's argument parser (examples/plan_cli.hpp): the bytes, split
// at NUL, are the arguments. Any command line must give a PlanCommand whose options pass
// PlanOptions::validate, or a cli::UsageError; anything else escaping (std::invalid_argument from
// an option the parser let through, std::out_of_range, std::bad_alloc) is a finding, as are
// crashes and undefined behaviour (an out-of-range conversion, for one).
#include <cstdint>
#include <string>
#include <vector>

#include "plan_cli.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> args(1);
  for (std::size_t i = 0; i < size; ++i) {
    if (data[i] == '\0')
      args.emplace_back();
    else
      args.back().push_back(static_cast<char>(data[i]));
  }
  if (args.size() > 64) return 0;
  try {
    const trigrasp::cli::PlanCommand command = trigrasp::cli::parse_plan_arguments(args);
    command.options.validate();  // the parser must not return options the planner refuses
  } catch (const trigrasp::cli::UsageError&) {
  }
  return 0;
}
