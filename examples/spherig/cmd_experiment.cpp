// `spherig experiment FILE... -o table.md`: the paper's experiment (its §6: torso, N_s ∈ {1,2,4},
// M1 / M2 / M1-A, PD 30 %, N_r 80) and the whole body on each character, as a markdown table
// with the METRICS.md figures, followed by a check of the paper's qualitative findings.
// --fi-csv writes the seed error f_i of every torso sphere's defining points in ray order (the
// paper's per-ray plots, its Figures 26-36; scripts/plot.py draws them).
#include <memory>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_util.h"
#include "commands.h"
#include "fit_options.h"
#include "spherig/character_fit.h"
#include "spherig/gltf_loader.h"
#include "spherig/metrics.h"
#include "spherig/sphere_fit.h"

namespace spherig::cli {
namespace {

struct ExperimentCommand {
  std::vector<std::string> files;
  std::string output;
  std::string fi_csv;
};

const char* kMethodNames[] = {"M1", "M2", "M1-A"};
constexpr FitMethod kMethods[] = {FitMethod::kM1, FitMethod::kM2, FitMethod::kM1A};

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

glm::vec3 contact_point(const TriangleMesh& m, const SurfaceSample& c) {
  const glm::uvec3 t = m.triangles[c.triangle];
  return (1.0f - c.barycentric.x - c.barycentric.y) * m.positions[t.x] + c.barycentric.x * m.positions[t.y] +
         c.barycentric.y * m.positions[t.z];
}

// Seed error and radius statistics over a set.
struct SetStats {
  double mean_radius = 0, f_sum = 0, f_mean = 0, f_min = 0;
};
SetStats set_stats(const TriangleMesh& mesh, const SphereSet& set) {
  SetStats s;
  uint32_t points = 0;
  s.f_min = INFINITY;
  std::vector<glm::vec3> pts;
  for (size_t i = 0; i < set.spheres.size(); ++i) {
    pts.clear();
    for (const SurfaceSample& c : set.contacts_of(i)) pts.push_back(contact_point(mesh, c));
    const SeedError e = seed_error(set.spheres[i].sphere, pts, {});
    s.f_sum += e.sum;
    points += e.count;
    if (e.count) s.f_min = std::min(s.f_min, e.min);
    s.mean_radius += set.spheres[i].sphere.radius;
  }
  if (!set.spheres.empty()) s.mean_radius /= double(set.spheres.size());
  s.f_mean = points ? s.f_sum / points : 0.0;
  if (!std::isfinite(s.f_min)) s.f_min = 0.0;
  return s;
}

// One CSV row per defining point of every sphere: f_i = r - |c - s_i| in % of D, the points in
// ray order within the sphere's arc (rays that missed are skipped, as in the paper's plots).
void append_fi_rows(std::string& csv, const std::string& file, uint32_t per_level, const char* method,
                    const TriangleMesh& mesh, const SphereSet& set, float diag) {
  std::vector<glm::vec3> pts;
  std::vector<float> f;
  char row[96];
  for (size_t i = 0; i < set.spheres.size(); ++i) {
    const FittedSphere& fs = set.spheres[i];
    pts.clear();
    for (const SurfaceSample& c : set.contacts_of(i)) pts.push_back(contact_point(mesh, c));
    f.assign(pts.size(), 0.0f);
    seed_error(fs.sphere, pts, f);
    for (size_t k = 0; k < f.size(); ++k) {
      std::snprintf(row, sizeof row, ",%u,%s,%zu,%d,%u,%zu,%.6g\n", per_level, method, i, fs.level, fs.arc, k,
                    100.0 * double(f[k]) / double(diag));
      csv += nlohmann::json(file).dump() + row;
    }
  }
}

std::vector<Sphere> plain(const SphereSet& set) {
  std::vector<Sphere> out;
  for (const FittedSphere& s : set.spheres) out.push_back(s.sphere);
  return out;
}

struct Finding {
  int held = 0, total = 0;
  std::string detail;
  void check(bool ok, const std::string& what) {
    ++total;
    held += ok ? 1 : 0;
    if (!ok) detail += (detail.empty() ? "" : "; ") + what;
  }
};

int run_experiment(const ExperimentCommand& cmd) {
  std::ostringstream md;
  md << "| character | rows below |\n|---|---|\n";
  md.str("");
  Finding m2_smaller, m1a_better, two_beat_one;
  std::string fi_csv = "character,per_level,method,sphere,level,arc,point,f_percent_d\n";
  for (const std::string& file : cmd.files) {
    auto loaded = load_character(file);
    if (!loaded) {
      std::fprintf(stderr, "spherig experiment: %s\n", loaded.error().message.c_str());
      return 1;
    }
    const Character& c = loaded.value();
    const TriangleMesh& mesh = c.bind_mesh;
    const float diag = bounding_box_diagonal(mesh);
    if (stderr_is_tty()) std::fprintf(stderr, "experiment: %s ...\r", file.c_str());
    md << "## " << file << "\n\n" << mesh.triangles.size() << " triangles, D = " << fmt("%.4g", diag)
       << " (bind pose).\n\n";

    // Torso, the paper's method alone.
    auto plan = plan_character_fit(c, CharacterFitOptions{});
    if (!plan) {
      std::fprintf(stderr, "spherig experiment: %s: %s\n", file.c_str(), plan.error().message.c_str());
      return 1;
    }
    const CharacterFit& p = plan.value();
    const RegionFitSpec* torso = nullptr;
    for (const RegionFitSpec& s : p.specs)
      if (p.regions.regions[s.label].part == BodyPart::kTorso) torso = &s;
    if (torso != nullptr) {
      TriangleMesh torso_mesh;
      torso_mesh.positions = mesh.positions;
      for (size_t t = 0; t < mesh.triangles.size(); ++t)
        if (p.triangle_region[t] == torso->label) torso_mesh.triangles.push_back(mesh.triangles[t]);
      md << "### Torso: the paper's method (no gap pass, no trimming), N_r = 80, PD = 30 %\n\n"
            "Coverage and uncovered distance on the torso's own surface; overhang and outside volume "
            "against the whole closed body (METRICS.md otherwise; lengths in % of D).\n\n"
            "| p | method | levels | spheres | mean radius | F | mean f_i | min f_i | coverage(0.5 %) | "
            "Hausdorff | outside volume |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
      std::map<std::pair<int, int>, SetStats> stats;
      for (uint32_t per_level : {1u, 2u, 4u})
        for (int m = 0; m < 3; ++m) {
          RegionFitSpec spec = *torso;
          spec.per_level = per_level;
          BodyFitOptions o;
          o.method = kMethods[m];
          o.gap_fill = false;
          o.max_overhang = 0.0f;
          auto fit = fit_body(mesh, p.triangle_region, std::span(&spec, 1), o);
          if (!fit) {
            std::fprintf(stderr, "spherig experiment: %s: %s\n", file.c_str(), fit.error().message.c_str());
            return 1;
          }
          const SphereSet& set = fit.value().set;
          const SetStats st = set_stats(mesh, set);
          stats[{int(per_level), m}] = st;
          if (!cmd.fi_csv.empty()) append_fi_rows(fi_csv, file, per_level, kMethodNames[m], mesh, set, diag);
          std::string coverage = "-", hausdorff = "-", outside = "-";
          if (!set.spheres.empty()) {
            MetricsOptions surface_only;
            surface_only.volume_points = 0;
            auto on_torso = evaluate_sphere_set(torso_mesh, plain(set), diag, surface_only);
            auto on_body = evaluate_sphere_set(mesh, plain(set), diag);
            if (on_torso && on_body) {
              const SphereSetMetrics &a = on_torso.value(), &b = on_body.value();
              coverage = fmt("%.1f %%", 100 * a.coverage[1]);
              hausdorff = fmt("%.2f", a.percent_of_diagonal(std::max(a.uncovered_max, b.overhang_max)));
              if (b.volume) outside = fmt("%.1f %%", 100 * b.volume->outside);
            }
          }
          md << "| " << per_level << " | " << kMethodNames[m] << " | " << fit.value().regions[0].kept_levels << " | "
             << set.spheres.size() << " | " << fmt("%.2f", 100 * st.mean_radius / diag) << " | "
             << fmt("%.4g", st.f_sum) << " | " << fmt("%.3f", 100 * st.f_mean / diag) << " | "
             << fmt("%.3f", 100 * st.f_min / diag) << " | " << coverage << " | " << hausdorff << " | " << outside
             << " |\n";
        }
      md << "\n";
      const std::string name = file.substr(file.find_last_of('/') + 1);
      for (int per_level : {1, 2, 4}) {
        const auto &m1 = stats[{per_level, 0}], &m2 = stats[{per_level, 1}], &m1a = stats[{per_level, 2}];
        m2_smaller.check(m2.mean_radius <= m1.mean_radius, name + " p=" + std::to_string(per_level));
        m1a_better.check(m1a.f_sum <= m1.f_sum + 1e-9, name + " p=" + std::to_string(per_level));
      }
      for (int m = 0; m < 3; ++m)
        two_beat_one.check(stats[{2, m}].f_mean < stats[{1, m}].f_mean, name + " " + kMethodNames[m]);
    }

    // The whole body.
    md << "### Whole body\n\n| configuration | method | spheres | mean f_i | coverage(0.5 %) | Hausdorff | "
          "outside volume | IoU | fit CPU time |\n|---|---|---|---|---|---|---|---|---|\n";
    struct Row {
      std::string name;
      FitMethod method;
      bool paper_only;
      uint32_t budget;
    };
    std::vector<Row> rows;
    for (int m = 0; m < 3; ++m) rows.push_back({"paper only", kMethods[m], true, 0});
    for (int m = 0; m < 3; ++m)
      rows.push_back({"spherig default (budget 128)", kMethods[m], false, kDefaultBudget});
    for (uint32_t b : {32u, 64u}) rows.push_back({"budget " + std::to_string(b), FitMethod::kM2, false, b});
    rows.push_back({"no budget", FitMethod::kM2, false, 0});
    for (const Row& row : rows) {
      CharacterFitOptions o;
      o.body.method = row.method;
      o.body.max_spheres = row.budget;
      if (row.paper_only) {
        o.body.gap_fill = false;
        o.body.max_overhang = 0.0f;
      }
      if (row.budget > 0 && row.budget < p.specs.size()) continue;
      const Stopwatch clock;
      auto fit = fit_character(c, o);
      const double seconds = clock.cpu();
      if (!fit) {
        std::fprintf(stderr, "spherig experiment: %s: %s\n", file.c_str(), fit.error().message.c_str());
        return 1;
      }
      const SphereSet& set = fit.value().body.set;
      const SetStats st = set_stats(mesh, set);
      auto m = evaluate_sphere_set(mesh, plain(set), diag);
      if (!m) {
        std::fprintf(stderr, "spherig experiment: %s: %s\n", file.c_str(), m.error().message.c_str());
        return 1;
      }
      const SphereSetMetrics& r = m.value();
      md << "| " << row.name << " | " << kMethodNames[int(row.method)] << " | " << set.spheres.size() << " | "
         << fmt("%.3f", 100 * st.f_mean / diag) << " | " << fmt("%.2f %%", 100 * r.coverage[1]) << " | "
         << fmt("%.2f", r.percent_of_diagonal(r.hausdorff)) << " | "
         << (r.volume ? fmt("%.1f %%", 100 * r.volume->outside) : "-") << " | "
         << (r.volume ? fmt("%.1f %%", 100 * r.volume->iou) : "-") << " | " << fmt("%.2f s", seconds) << " |\n";
    }
    md << "\n";
  }
  auto finding = [&](const char* claim, const Finding& f) {
    md << "- " << claim << ": holds in " << f.held << " of " << f.total << " cases"
       << (f.detail.empty() ? "" : " (not in: " + f.detail + ")") << ".\n";
  };
  md << "## The paper's qualitative findings, checked on the torso rows\n\n";
  finding("M2 spheres are smaller than M1 spheres (mean radius)", m2_smaller);
  finding("M1-A lowers the seed error F of M1", m1a_better);
  finding("Two spheres per level fit the torso better than one (mean f_i)", two_beat_one);

  std::string problem;
  if (!write_atomically(cmd.output, md.str(), &problem) ||
      (!cmd.fi_csv.empty() && !write_atomically(cmd.fi_csv, fi_csv, &problem))) {
    std::fprintf(stderr, "spherig experiment: %s\n", problem.c_str());
    return 1;
  }
  std::printf("%s", md.str().c_str());
  return 0;
}

}  // namespace

void add_experiment_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("experiment", "Run the paper's experiment grid and the whole body; markdown table out");
  auto c = std::make_shared<ExperimentCommand>();  // owned by the callback below
  cmd->add_option("files", c->files, "glTF 2.0 characters")->required();
  cmd->add_option("-o,--output", c->output, "output markdown file")->required();
  cmd->add_option("--fi-csv", c->fi_csv, "per-ray seed error f_i of the torso spheres (M1, M2, M1-A; p = 1, 2, 4)");
  cmd->callback([c, &exit_code] { exit_code = run_experiment(*c); });
}

}  // namespace spherig::cli
