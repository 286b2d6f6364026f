#!/usr/bin/python3
"""report_links_test.py REPORT.md: the main job's report has every section, each relative link
and image in it names a file that exists, and nothing is reported missing (the figures may be,
only when matplotlib is not importable)."""
import os
import re
import sys

SECTIONS = ["## Rest-pose fit", "## Every clip", "## Self-collision", "## Animated glTF", "## Pictures",
            "## The paper's experiment", "## Per-frame figures"]


def main():
    report = sys.argv[1]
    text = open(report).read()
    base = os.path.dirname(report)
    problems = [f"no section {s!r}" for s in SECTIONS if s not in text]
    links = re.findall(r"\]\(([^)]+)\)", text)
    problems += [f"link {l}: no such file" for l in links if not os.path.exists(os.path.join(base, l))]
    try:
        import matplotlib  # noqa: F401
        plots_optional = False
    except ImportError:
        plots_optional = True
    for line in text.splitlines():
        if line.startswith("Not produced") and not (plots_optional and line == "Not produced in this run: the plots."):
            problems.append(line)
    if plots_optional:
        problems = [p for p in problems if p != "no section '## Per-frame figures'"]
    for p in problems:
        print(f"FAIL {report}: {p}")
    print(f"{report}: {len(links)} links, {len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
