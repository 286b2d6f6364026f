#!/usr/bin/python3
"""plot_test.py PLOT_SCRIPT INPUT_DIR OUT_DIR: runs scripts/plot.py on the small CSVs in
INPUT_DIR (cut from real spherig play / bench / experiment outputs) as PNG and as SVG, and
checks every figure: PNG signature and IHDR size 1200 x 900, SVG root element with the same
size in points; then that a missing column fails with exit code 1 and one line naming it.
Exit code 77 (ctest: skipped) when matplotlib is not importable."""
import os
import struct
import subprocess
import sys

FIGURES = ["play_metrics", "self_collision", "fi_p1", "fi_p2"]


def main():
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        print("plot_test: matplotlib missing (python3-matplotlib), skipped")
        return 77
    script, inputs, out = sys.argv[1:4]
    args = [sys.executable, script, "--frames", os.path.join(inputs, "frames.csv"),
            "--self-collision", os.path.join(inputs, "self_collision.csv"), "--fi", os.path.join(inputs, "fi.csv")]
    ok = True
    for fmt in ("png", "svg"):
        directory = os.path.join(out, fmt)
        for name in FIGURES:
            path = os.path.join(directory, f"{name}.{fmt}")
            if os.path.exists(path):
                os.remove(path)
        subprocess.run(args + ["-o", directory, "--format", fmt], check=True)
        for name in FIGURES:
            path = os.path.join(directory, f"{name}.{fmt}")
            if not os.path.exists(path):
                print(f"FAIL {path}: not written")
                ok = False
                continue
            with open(path, "rb") as f:
                data = f.read()
            if fmt == "png":
                good = data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR"
                size = struct.unpack(">II", data[16:24]) if good else None
                good = good and size == (1200, 900)
            else:
                text = data.decode("utf-8", "replace")
                size = 'width="864pt" height="648pt"' in text  # 12 x 9 inches at 72 points
                good = text.lstrip().startswith("<?xml") and "<svg" in text and size
            print(f"{'ok' if good else 'FAIL'} {path}: {len(data)} bytes, size {size}")
            ok = ok and good
    bad = subprocess.run([sys.executable, script, "--frames", os.path.join(inputs, "fi.csv"), "-o", out],
                         capture_output=True, text=True)
    lines = bad.stderr.strip().splitlines()
    good = bad.returncode == 1 and len(lines) == 1 and "no column" in lines[0]
    print(f"{'ok' if good else 'FAIL'} missing column: exit {bad.returncode}, stderr {bad.stderr.strip()!r}")
    ok = ok and good
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
