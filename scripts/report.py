#!/usr/bin/env python3
"""report.py OUT_DIR: writes OUT_DIR/report.md for the main job (scripts/demo.sh), linking what
it wrote and stating its key figures, every one read from the tools' own outputs in OUT_DIR:

  spheres.json          spherig fit (sphere count, METRICS.md figures)
  fit.txt               spherig fit's stdout (fit time)
  frames.csv            spherig play (per-frame figures; worst frame per clip)
  play.txt              spherig play's stdout (goal lines)
  self_collision.jsonl  spherig bench self-collision --json (precision, recall, speed)
  *.glb                 spherig play --export (nodes, animations: read from the GLB itself)
  experiment.md         spherig experiment (the paper's findings lines)
  render_*.png, plots/  spherig render, scripts/plot.py

Standard library only. A missing input leaves its section out with a line saying so.
"""
import csv
import glob
import json
import os
import re
import struct
import sys


def read_json(path):
    with open(path) as f:
        return json.load(f)


def glb_summary(path):
    """Nodes, sphere nodes and animations of a binary glTF, from its JSON chunk."""
    with open(path, "rb") as f:
        data = f.read()
    magic, _, _ = struct.unpack("<III", data[:12])
    if magic != 0x46546C67:
        raise ValueError(f"{path}: not a binary glTF")
    length, kind = struct.unpack("<II", data[12:20])
    doc = json.loads(data[20:20 + length])
    nodes = doc.get("nodes", [])
    spheres = sum(1 for n in nodes if re.fullmatch(r"sphere_\d+_.+", n.get("name", "")) and
                  not n["name"].endswith("_contact"))
    return {"bytes": len(data), "nodes": len(nodes), "spheres": spheres,
            "animations": [a.get("name", f"#{i}") for i, a in enumerate(doc.get("animations", []))]}


def main():
    if len(sys.argv) != 2:
        print("usage: report.py OUT_DIR", file=sys.stderr)
        return 2
    out = sys.argv[1]
    path = lambda name: os.path.join(out, name)  # noqa: E731
    md = ["# spherig: the main job", ""]
    missing = []

    if os.path.exists(path("spheres.json")):
        doc = read_json(path("spheres.json"))
        m = doc.get("metrics", {})
        cov = m.get("coverage", {})
        fit_time = ""
        if os.path.exists(path("fit.txt")):
            hit = re.search(r"fit ([\d.]+) s \(CPU ([\d.]+) s\)", open(path("fit.txt")).read())
            if hit:
                fit_time = f", fitted in {hit.group(1)} s ({hit.group(2)} s of CPU)"
        md += [f"Character `{doc.get('source')}`: {doc['mesh']['triangles']} triangles, "
               f"D = {doc['diagonal']:.4g} (bounding-box diagonal, bind pose).", "",
               "## Rest-pose fit ([spheres.json](spheres.json), [fit report](fit.txt))", "",
               f"- {m.get('sphere_count')} spheres over {len(doc.get('regions', []))} regions{fit_time};"]
        if "0.005" in cov:
            md.append(f"- coverage(0.5 % D) {100 * cov['0.005']:.2f} %, Hausdorff "
                      f"{m.get('hausdorff_percent_D', float('nan')):.2f} % D, outside volume "
                      f"{100 * m.get('outside_volume', float('nan')):.1f} %, IoU {100 * m.get('iou', float('nan')):.1f} %;")
        if "seed_error" in m:
            md.append(f"- seed error: mean f_i {100 * m['seed_error']['mean_f'] / doc['diagonal']:.3f} % D "
                      f"(F = {m['seed_error']['F']:.4g}).")
        md.append("")
    else:
        missing.append("spheres.json")

    if os.path.exists(path("frames.csv")):
        with open(path("frames.csv"), newline="") as f:
            rows = list(csv.DictReader(f))
        clips = {}
        for r in rows:
            if r["clip_index"] != "-1":
                clips.setdefault(r["clip"], []).append(r)
        md += ["## Every clip, spheres refitted per frame ([frames.csv](frames.csv), [summary](play.txt), "
               "[figure](plots/play_metrics.png))", "",
               "| clip | frames | worst coverage(0.5 % D) | worst Hausdorff (% D) | mean refit (ms) |",
               "|---|---|---|---|---|"]
        for name, cr in clips.items():
            worst_c = min(cr, key=lambda r: float(r["coverage_0.5"]))
            worst_h = max(cr, key=lambda r: float(r["hausdorff"]))
            ms = sum(float(r["refit_ms"]) for r in cr) / len(cr)
            md.append(f"| {name} | {len(cr)} | {float(worst_c['coverage_0.5']):.2f} % at t {float(worst_c['t']):.3g} s | "
                      f"{float(worst_h['hausdorff']):.3f} at t {float(worst_h['t']):.3g} s | {ms:.3f} |")
        if os.path.exists(path("play.txt")):
            goal = [l.strip() for l in open(path("play.txt")) if l.startswith("goals ")]
            if goal:
                md += ["", f"spherig play: {goal[-1]}."]
        md.append("")
    else:
        missing.append("frames.csv")

    if os.path.exists(path("self_collision.jsonl")):
        lines = [json.loads(l) for l in open(path("self_collision.jsonl")) if l.strip()]
        total = next((l for l in lines if l["clip"] == "all clips"), lines[-1] if lines else None)
        if total:
            md += ["## Self-collision against the exact mesh ([per-frame CSV](self_collision.csv), "
                   "[summary](self_collision.txt), [figure](plots/self_collision.png))", "",
                   f"- over {total['frames']} frames, {total['items']} (frame, region pair) items: precision "
                   f"{total['precision']:.3f}, recall {total['recall']:.3f}, F1 {total['f1']:.3f};",
                   f"- query: spheres {1e6 * total['sphere_query_s']:.2g} µs, exact mesh "
                   f"{1e6 * total['exact_query_s']:.3g} µs per frame ({total['speed_ratio']:.0f}x); whole path "
                   f"{total['path_ratio']:.1f}x (machine load affects these).", ""]
            worst = total.get("worst_miss")
            if worst:
                md[-1:] = [f"- worst miss: {worst['pair']} at frame {worst['frame']} (t {worst['t']:.3g} s).", ""]
    else:
        missing.append("self_collision.jsonl")

    glbs = sorted(glob.glob(path("*.glb")))
    if glbs:
        md += ["## Animated glTF", ""]
        for g in glbs:
            s = glb_summary(g)
            name = os.path.basename(g)
            md.append(f"- [{name}]({name}): {s['bytes'] / 1e6:.1f} MB, {s['spheres']} sphere nodes, animations "
                      f"{', '.join(s['animations'])}; opens in Blender, three.js or Babylon (contacting spheres "
                      f"switch to the magenta contact material).")
        md.append("")
    else:
        missing.append("the animated glTF")

    captions = {"front": "rest fit, front", "side": "rest fit, side", "threequarter": "rest fit, three-quarter",
                "sheet": "contact sheet", "turntable": "turntable of the rest fit"}
    renders = [k for k in captions if os.path.exists(path(f"render_{k}.png"))]
    if renders:
        md += ["## Pictures (spherig render, no GPU)", "",
               "Spheres coloured by region, spheres in self-contact magenta, red dots: surface samples farther "
               "than 0.5 % D outside every sphere (the paper's Figure 23 view).", ""]
        for k in renders:
            caption = captions[k]
            cameras = path(f"cameras/render_{k}.json")
            if os.path.exists(cameras):
                frames = read_json(cameras)["frames"]
                if frames and frames[0]["clip"] != "rest":
                    caption += f" of {frames[0]['clip']}, t {frames[0]['t']:.3g} to {frames[-1]['t']:.3g} s"
            md.append(f"![{caption}](render_{k}.png)")
            md.append(f"*{caption}*")
            md.append("")
    else:
        missing.append("the renders")

    if os.path.exists(path("experiment.md")):
        findings = [l.rstrip() for l in open(path("experiment.md")) if "holds in" in l]
        fi = sorted(glob.glob(path("plots/fi_p*.png")))
        md += ["## The paper's experiment on the torso ([experiment.md](experiment.md), [per-ray f_i](fi.csv))", ""]
        md += findings + [""]
        md += [f"![{os.path.basename(p)}](plots/{os.path.basename(p)})" for p in fi] + [""]
    else:
        missing.append("experiment.md")

    plots = [p for p in ("play_metrics", "self_collision") if os.path.exists(path(f"plots/{p}.png"))]
    if plots:
        md += ["## Per-frame figures (scripts/plot.py)", ""] + [f"![{p}](plots/{p}.png)" for p in plots] + [""]
    else:
        missing.append("the plots")
    if missing:
        md += [f"Not produced in this run: {', '.join(missing)}.", ""]

    with open(path("report.md"), "w") as f:
        f.write("\n".join(md))
    print(f"wrote {path('report.md')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
