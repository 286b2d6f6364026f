#!/usr/bin/python3
"""Figures from the CSVs of the spherig tools, as PNG or SVG (matplotlib, Debian's
python3-matplotlib: run with /usr/bin/python3).

  /usr/bin/python3 scripts/plot.py [--frames frames.csv] [--self-collision bench.csv]
                                   [--fi fi.csv] -o DIR [--format png|svg]

--frames          `spherig play -o` per-frame CSV  -> DIR/play_metrics: coverage(0.5 % D),
                  Hausdorff and mean f_i (% of D) and refit time per frame, one line per clip,
                  the rest pose dashed
--self-collision  `spherig bench self-collision --csv` -> DIR/self_collision: contacts per frame
                  (exact mesh vs spheres) and query times per frame, one line per clip
--fi              `spherig experiment --fi-csv` -> DIR/fi_p<N>: the paper's per-ray f_i plots,
                  one panel per torso sphere, M1 / M2 / M1-A (first character in the file)

Every figure is 1200 x 900 pixels (PNG, 100 dpi). Prints one line per file written. Exit code 1
with one line on stderr when an input is missing or lacks a column.
"""
import argparse
import csv
import os
import sys

WIDTH_IN, HEIGHT_IN, DPI = 12.0, 9.0, 100
METHOD_STYLE = {"M1": ("tab:blue", "-"), "M2": ("tab:orange", "--"), "M1-A": ("tab:green", ":")}


def fail(message):
    print(f"plot.py: {message}", file=sys.stderr)
    sys.exit(1)


def read_csv(path, columns):
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        fail(f"{path}: {e.strerror}")
    if not rows:
        fail(f"{path}: no rows")
    missing = [c for c in columns if c not in rows[0]]
    if missing:
        fail(f"{path}: no column {', '.join(missing)}")
    return rows


def by_clip(rows, key="clip"):
    clips = {}
    for r in rows:
        clips.setdefault(r[key], []).append(r)
    return clips


def save(fig, out_dir, name, fmt):
    path = os.path.join(out_dir, f"{name}.{fmt}")
    # No timestamps in the files: the same CSVs give the same bytes.
    metadata = {"Date": None} if fmt == "svg" else {"Software": None}
    fig.savefig(path, format=fmt, dpi=DPI, metadata=metadata)
    print(f"wrote {path}")


def plot_frames(plt, path, out_dir, fmt):
    rows = read_csv(path, ["clip", "t", "coverage_0.5", "hausdorff", "mean_f", "refit_ms"])
    clips = by_clip(rows)
    rest = clips.pop("rest", [None])[0]
    panels = [("coverage_0.5", "coverage(0.5 % D) [%]"), ("hausdorff", "Hausdorff [% D]"),
              ("mean_f", "mean f_i [% D]"), ("refit_ms", "refit [ms per frame]")]
    fig, axes = plt.subplots(len(panels), 1, figsize=(WIDTH_IN, HEIGHT_IN), sharex=True)
    for ax, (column, label) in zip(axes, panels):
        for name, clip_rows in clips.items():
            ax.plot([float(r["t"]) for r in clip_rows], [float(r[column]) for r in clip_rows], label=name)
        if rest is not None and column != "refit_ms":
            ax.axhline(float(rest[column]), color="grey", linestyle="--", linewidth=1, label="rest pose")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="lower right", fontsize="small", ncol=3)
    axes[-1].set_xlabel("clip time [s]")
    fig.suptitle(f"spherig play: per-frame figures ({os.path.basename(path)})")
    save(fig, out_dir, "play_metrics", fmt)
    plt.close(fig)


def plot_self_collision(plt, path, out_dir, fmt):
    rows = read_csv(path, ["clip", "t", "tp", "fp", "fn", "sphere_query_s", "exact_query_s"])
    clips = by_clip(rows)
    fig, axes = plt.subplots(2, 1, figsize=(WIDTH_IN, HEIGHT_IN), sharex=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, (name, clip_rows) in enumerate(clips.items()):
        c = colours[i % len(colours)]
        t = [float(r["t"]) for r in clip_rows]
        exact = [int(r["tp"]) + int(r["fn"]) for r in clip_rows]
        spheres = [int(r["tp"]) + int(r["fp"]) for r in clip_rows]
        axes[0].plot(t, exact, color=c, label=f"{name}: exact mesh")
        axes[0].plot(t, spheres, color=c, linestyle="--", label=f"{name}: spheres")
        axes[1].semilogy(t, [1e6 * float(r["exact_query_s"]) for r in clip_rows], color=c, label=f"{name}: exact mesh")
        axes[1].semilogy(t, [1e6 * float(r["sphere_query_s"]) for r in clip_rows], color=c, linestyle="--",
                         label=f"{name}: spheres")
    axes[0].set_ylabel("region pairs in contact")
    axes[1].set_ylabel("query time [µs per frame]")
    axes[1].set_xlabel("clip time [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize="small", ncol=2)
    fig.suptitle(f"spherig bench self-collision: contacts and query times ({os.path.basename(path)})")
    save(fig, out_dir, "self_collision", fmt)
    plt.close(fig)


def plot_fi(plt, path, out_dir, fmt):
    rows = read_csv(path, ["character", "per_level", "method", "sphere", "level", "point", "f_percent_d"])
    character = rows[0]["character"]
    rows = [r for r in rows if r["character"] == character]
    for per_level in sorted({int(r["per_level"]) for r in rows}):
        spheres = {}
        for r in rows:
            if int(r["per_level"]) == per_level:
                spheres.setdefault(int(r["sphere"]), {}).setdefault(r["method"], []).append(r)
        n = len(spheres)
        cols = min(4, n)
        grid_rows = (n + cols - 1) // cols
        fig, axes = plt.subplots(grid_rows, cols, figsize=(WIDTH_IN, HEIGHT_IN), squeeze=False)
        for ax in axes.flat[n:]:
            ax.set_visible(False)
        for ax, (sphere, methods) in zip(axes.flat, sorted(spheres.items())):
            for method, points in methods.items():
                colour, style = METHOD_STYLE.get(method, ("black", "-"))
                ax.plot([int(p["point"]) for p in points], [float(p["f_percent_d"]) for p in points], color=colour,
                        linestyle=style, label=f"{method} (level {points[0]['level']})")
            ax.set_title(f"sphere {sphere}", fontsize="small")
            ax.tick_params(labelsize="x-small")
            ax.grid(alpha=0.3)
            ax.legend(fontsize="xx-small")
        fig.supylabel("f_i = r − |c − s_i|  [% D]")
        fig.supxlabel("defining point (ray order within the arc)")
        fig.suptitle(f"Torso of {os.path.basename(character)}: per-ray seed error, p = {per_level} spheres per level")
        save(fig, out_dir, f"fi_p{per_level}", fmt)
        plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description="Figures from spherig's CSVs")
    parser.add_argument("--frames", help="spherig play per-frame CSV")
    parser.add_argument("--self-collision", help="spherig bench self-collision --csv output")
    parser.add_argument("--fi", help="spherig experiment --fi-csv output")
    parser.add_argument("-o", "--output", required=True, help="directory for the figures")
    parser.add_argument("--format", choices=["png", "svg"], default="png")
    args = parser.parse_args()
    if not (args.frames or args.self_collision or args.fi):
        fail("nothing to plot: give --frames, --self-collision or --fi")
    try:
        import matplotlib
    except ImportError:
        fail("matplotlib is missing: install python3-matplotlib (scripts/setup.sh) and run /usr/bin/python3")
    matplotlib.use("Agg")
    matplotlib.rcParams["svg.hashsalt"] = "spherig"
    import matplotlib.pyplot as plt

    os.makedirs(args.output, exist_ok=True)
    if args.frames:
        plot_frames(plt, args.frames, args.output, args.format)
    if args.self_collision:
        plot_self_collision(plt, args.self_collision, args.output, args.format)
    if args.fi:
        plot_fi(plt, args.fi, args.output, args.format)


if __name__ == "__main__":
    main()
