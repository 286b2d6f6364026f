// The fitting options shared by every subcommand that fits (fit, experiment, ...): registered
// on the command line as text, then parsed and checked into CharacterFitOptions.
#pragma once

#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json_fwd.hpp>

#include "spherig/character_fit.h"
#include "spherig/result.h"

namespace spherig::cli {

struct FitArguments {
  uint32_t rays = 80;
  std::string delta = "auto";          // "auto" or a step in model units
  std::string per_level = "torso=2,limbs=1";
  std::string method = "m2";           // m1 | m2 | m1a
  double pd = 0.3;
  std::string max_spheres;             // "N" (0 = none), "N,region=M,...", "region=M,..."; no N: kDefaultBudget
  bool gap_fill = true;
  bool descent = true;
  double coverage_target = 0.997;
  double max_overhang = 0.01;          // fraction of D; 0 = no trimming
};

// Adds --rays, --delta, --per-level, --method, --pd, --max-spheres, --no-gap-fill, --no-descent,
// --coverage-target, --max-overhang to `cmd`.
void add_fit_arguments(CLI::App& cmd, FitArguments& args);

// Parses and validates; the error names the option and the bad value.
Result<CharacterFitOptions> parse_fit_arguments(const FitArguments& args);

// The parameters as they go into the spheres JSON; `budget` is the total budget the fit
// applied (BodyFit::max_spheres: the default resolved).
nlohmann::json fit_parameters_json(const FitArguments& args, const CharacterFitOptions& options, uint32_t budget);

}  // namespace spherig::cli
