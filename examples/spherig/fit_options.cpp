#include "fit_options.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include <nlohmann/json.hpp>

#include "spherig/sphere_fit.h"

namespace spherig::cli {
namespace {

// Splits "a,b,c" (empty pieces dropped).
std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> parts;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, sep);)
    if (!item.empty()) parts.push_back(item);
  return parts;
}

bool parse_count(const std::string& text, uint32_t& out) {
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos || text.size() > 9) return false;
  out = uint32_t(std::strtoul(text.c_str(), nullptr, 10));
  return true;
}

}  // namespace

void add_fit_arguments(CLI::App& cmd, FitArguments& a) {
  cmd.add_option("--rays", a.rays, "rays per disk N_r (>= 3)")->capture_default_str();
  cmd.add_option("--delta", a.delta, "level step: auto (from edge length and extent) or model units")
      ->capture_default_str();
  cmd.add_option("--per-level", a.per_level, "spheres per level p: N for all, or torso=N,limbs=M")
      ->capture_default_str();
  cmd.add_option("--method", a.method, "m1 (mean), m2 (Welzl minimum ball) or m1a (adjusted M1)")
      ->capture_default_str();
  cmd.add_option("--pd", a.pd, "penetration depth between kept levels, in [0, 1)")->capture_default_str();
  cmd.add_option("--max-spheres", a.max_spheres,
                 "budget: N overall (0 = none), region=M per region, or both (N,torso=8); default " +
                     std::to_string(kDefaultMaxSpheres) + " overall, or one per region if there are more");
  cmd.add_flag("!--no-gap-fill", a.gap_fill, "keep only the paper's level spheres");
  cmd.add_flag("!--no-descent", a.descent, "no joint descent on the spheres after polish (union_descent.h)");
  cmd.add_option("--coverage-target", a.coverage_target, "share of the surface the gap pass covers")
      ->capture_default_str();
  cmd.add_option("--max-overhang", a.max_overhang,
                 "trim level spheres reaching further out of the body (fraction of D, 0 = off)")
      ->capture_default_str();
}

Result<CharacterFitOptions> parse_fit_arguments(const FitArguments& a) {
  CharacterFitOptions o;
  o.body.rays = a.rays;
  if (a.rays < 3 || a.rays > 65536) return Error{"--rays must be in [3, 65536], got " + std::to_string(a.rays)};
  if (a.delta != "auto") {
    char* end = nullptr;
    const double d = std::strtod(a.delta.c_str(), &end);
    if (end == a.delta.c_str() || *end != '\0' || !std::isfinite(d) || d <= 0.0)
      return Error{"--delta must be 'auto' or a number > 0, got '" + a.delta + "'"};
    o.body.delta = float(d);
  }
  for (const std::string& part : split(a.per_level, ',')) {
    const auto eq = part.find('=');
    uint32_t p = 0;
    const std::string key = eq == std::string::npos ? "" : part.substr(0, eq);
    if (!parse_count(eq == std::string::npos ? part : part.substr(eq + 1), p) || p == 0)
      return Error{"--per-level: '" + part + "' is not N, torso=N or limbs=N with N >= 1"};
    if (key.empty()) o.torso_per_level = o.limb_per_level = p;
    else if (key == "torso") o.torso_per_level = p;
    else if (key == "limbs") o.limb_per_level = p;
    else return Error{"--per-level: unknown key '" + key + "' (torso or limbs)"};
  }
  for (uint32_t p : {o.torso_per_level, o.limb_per_level})
    if (a.rays % p != 0)
      return Error{"--per-level " + std::to_string(p) + " does not divide --rays " + std::to_string(a.rays)};
  if (a.method == "m1") o.body.method = FitMethod::kM1;
  else if (a.method == "m2") o.body.method = FitMethod::kM2;
  else if (a.method == "m1a") o.body.method = FitMethod::kM1A;
  else return Error{"--method must be m1, m2 or m1a, got '" + a.method + "'"};
  if (!(a.pd >= 0.0 && a.pd < 1.0)) return Error{"--pd must be in [0, 1), got " + std::to_string(a.pd)};
  o.body.pd = float(a.pd);
  o.body.max_spheres = kDefaultBudget;
  for (const std::string& part : split(a.max_spheres, ',')) {
    const auto eq = part.find('=');
    uint32_t n = 0;
    if (!parse_count(eq == std::string::npos ? part : part.substr(eq + 1), n) || (n == 0 && eq != std::string::npos))
      return Error{"--max-spheres: '" + part + "' is not N (0 = none) or region=N with N >= 1"};
    if (eq == std::string::npos) o.body.max_spheres = n;
    else o.region_budgets.emplace_back(part.substr(0, eq), n);
  }
  o.body.gap_fill = a.gap_fill;
  if (!a.descent) o.body.descent_steps = 0;
  if (!(a.coverage_target >= 0.0 && a.coverage_target <= 1.0))
    return Error{"--coverage-target must be in [0, 1], got " + std::to_string(a.coverage_target)};
  o.body.coverage_target = float(a.coverage_target);
  if (!(a.max_overhang >= 0.0 && a.max_overhang < 1.0))
    return Error{"--max-overhang must be in [0, 1) (a fraction of D), got " + std::to_string(a.max_overhang)};
  o.body.max_overhang = float(a.max_overhang);
  return o;
}

nlohmann::json fit_parameters_json(const FitArguments& a, const CharacterFitOptions& o, uint32_t budget) {
  nlohmann::json budgets = nlohmann::json::object();
  for (const auto& [name, n] : o.region_budgets) budgets[name] = n;
  return {{"rays", o.body.rays},
          {"delta", a.delta == "auto" ? nlohmann::json("auto") : nlohmann::json(o.body.delta)},
          {"per_level", {{"torso", o.torso_per_level}, {"limbs", o.limb_per_level}}},
          {"method", a.method},
          {"pd", o.body.pd},
          {"gap_fill", o.body.gap_fill},
          {"descent_steps", o.body.descent_steps},
          {"coverage_target", o.body.coverage_target},
          {"coverage_epsilon", o.body.coverage_epsilon},
          {"max_overhang", o.body.max_overhang},
          {"max_spheres", budget},
          {"region_budgets", budgets}};
}

}  // namespace spherig::cli
