#!/usr/bin/env python3
"""Runs ratsim_bench (and optionally an older build of it) and writes the tables of docs/benchmarks.md.

    bench/benchmarks_table.py --bench build/ratsim_bench [--baseline OLD/ratsim_bench] [--write-doc]

Each benchmark runs with --benchmark_repetitions (default 3) and JSON output; a table cell is the
median CPU time of the repetitions (single-threaded code: CPU time is the time on an idle core and
is less disturbed than wall time on a shared machine). With --baseline, the older program runs the
same benchmarks right after the new one, group by group, so "before" and "after" come from one
invocation on the same machine state. A baseline is a build of another revision with this
revision's bench/ sources (they use the public API only), e.g.:

    git worktree add --detach /tmp/base REV && cp bench/*.cpp bench/*.h bench/CMakeLists.txt /tmp/base/bench/
    cmake -S /tmp/base -B /tmp/base/build -G Ninja -DCMAKE_BUILD_TYPE=Release -DRATSIM_BUILD_TESTS=OFF
    cmake --build /tmp/base/build --target ratsim_bench

--write-doc replaces the text between the markers in docs/benchmarks.md; without it the tables go
to stdout. --sim also runs bench/benchmarks_sim_table.py (ratsim_sim_bench's levers and the default
run) and writes docs/benchmarks_sim.md's table, so one command regenerates both documents:

    bench/benchmarks_table.py --sim --write-doc
"""
import argparse
import json
import pathlib
import subprocess
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import benchmarks_sim_table  # noqa: E402  (beside this file)

BEGIN, END = "<!-- benchmarks_table: begin -->", "<!-- benchmarks_table: end -->"

# (label, benchmark run name, value, unit, target, lower is better). value: "cpu" = CPU time per
# iteration, "rate" = items per second, or a counter name.
ROWS = [
    ("Prepare, 240x200 aerial frame", "BM_PrepareFrame", "cpu", "us", 40, True),
    ("Prepare's steps through OpenCV's calls (the code before)", "BM_PrepareFrameOpenCv", "cpu", "us", None, True),
    ("Whole core, park stream, given odometry", "BM_CoreParkStream/odometry:1", "rate", "frames/s", 4000, False),
    ("Whole core, park stream, visual odometry", "BM_CoreParkStream/odometry:0", "rate", "frames/s", None, False),
    ("Pipeline::Process, ~1,000 templates", "BM_PipelineProcess", "cpu", "ms", None, True),
    ("Visual odometry per frame, 240x200", "BM_VisualOdometry", "cpu", "us", None, True),
    ("Pose cells Step() + PathIntegrate(), 21x21x36", "BM_PoseCellStepPathIntegrate/dim_xy:21", "cpu", "us", 500, True),
    ("Pose cells Step() + PathIntegrate(), 30x30x36", "BM_PoseCellStepPathIntegrate/dim_xy:30", "cpu", "us", None, True),
    ("Relax(10), 1,000 experiences, per link per loop", "BM_ExperienceMapRelax/experiences:1000", "time_per_link_loop", "ns", 10, True),
    ("Relax(10), 5,000 experiences, per link per loop", "BM_ExperienceMapRelax/experiences:5000", "time_per_link_loop", "ns", 10, True),
    ("Relax(10) with the settle test, 5,000 experiences, per link per loop", "BM_ExperienceMapRelaxSettleCheck/experiences:5000", "time_per_link_loop", "ns", None, True),
    ("A road frame's relaxation (Relax(20), link budget), 10,000 experiences", "BM_ExperienceMapRelaxBudget/experiences:10000", "cpu", "ms", None, True),
    ("A road frame's relaxation (Relax(20), link budget), 40,000 experiences", "BM_ExperienceMapRelaxBudget/experiences:40000", "cpu", "ms", None, True),
    ("Matching, Milford et al. 2011 settings, recall, 1,000 templates, per template", "BM_TemplateRecall/seed:0/templates:1000", "time_per_template", "ns", 1000, True),
    ("Matching, Milford et al. 2011 settings, novel, 1,000 templates, per template", "BM_TemplateNovel/seed:0/templates:1000", "time_per_template", "ns", 1000, True),
    ("Matching, Milford et al. 2011 settings, novel, 20,000 templates, per template", "BM_TemplateNovel/seed:0/templates:20000", "time_per_template", "ns", 1000, True),
    ("TemplateSearch, 1,000 templates, recall", "BM_TemplateSearch/templates:1000/recall:1/fast:1", "cpu", "ms", None, True),
    ("TemplateSearch, 10,000 templates, recall", "BM_TemplateSearch/templates:10000/recall:1/fast:1", "cpu", "ms", None, True),
    ("TemplateSearch, 100,000 templates, recall", "BM_TemplateSearch/templates:100000/recall:1/fast:1", "cpu", "ms", 3, True),
    ("ViewTemplates::Match (in order), 100,000 templates, recall", "BM_TemplateSearch/templates:100000/recall:1/fast:0", "cpu", "ms", None, True),
    ("TemplateSearch, 100,000 templates, novel", "BM_TemplateSearch/templates:100000/recall:0/fast:1", "cpu", "ms", None, True),
    ("ViewTemplates::Match (in order), 100,000 templates, novel", "BM_TemplateSearch/templates:100000/recall:0/fast:0", "cpu", "ms", None, True),
]
# Groups run one after the other (new, then baseline), so drift on a shared machine hits both.
GROUPS = ["BM_PrepareFrame", "BM_CoreParkStream", "BM_PipelineProcess|BM_VisualOdometry",
          "BM_PoseCellStepPathIntegrate", "BM_ExperienceMapRelax",
          "BM_Template(Recall|Novel)/seed:0/templates:(1000|20000)$", "BM_TemplateSearch"]
SCALE = {"us": 1e6, "ns": 1e9}


def run(program, pattern, repetitions, optional=False):
    cmd = [program, f"--benchmark_filter={pattern}", f"--benchmark_repetitions={repetitions}",
           "--benchmark_report_aggregates_only=true", "--benchmark_format=json"]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if optional and (done.returncode != 0 or not done.stdout.strip()):
        return {}  # an older program without these benchmarks
    if done.returncode != 0:
        sys.exit(f"{' '.join(cmd)} exited {done.returncode}: {done.stderr.strip()}")
    out = {}
    for b in json.loads(done.stdout)["benchmarks"]:
        if b.get("aggregate_name") == "median":
            out[b["run_name"]] = b
    return out


def value(b, kind, unit):
    if b is None:
        return None
    if kind == "rate":
        return b["items_per_second"]
    if kind == "cpu":
        factor = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}[b["time_unit"]]  # -> us
        return b["cpu_time"] * factor / {"us": 1.0, "ms": 1e3}[unit]
    return b[kind] * SCALE[unit] if kind in b else None


def fmt(v):
    if v is None:
        return "-"
    return f"{v:,.0f}" if v >= 100 else f"{v:.3g}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bench", default="build/ratsim_bench")
    ap.add_argument("--baseline", help="ratsim_bench built from an older revision")
    ap.add_argument("--repetitions", type=int, default=3)
    ap.add_argument("--write-doc", action="store_true")
    ap.add_argument("--doc", default=str(pathlib.Path(__file__).resolve().parent.parent / "docs/benchmarks.md"))
    ap.add_argument("--sim", action="store_true", help="also docs/benchmarks_sim.md (benchmarks_sim_table.py)")
    benchmarks_sim_table.add_arguments(ap)
    a = ap.parse_args()
    if a.sim:
        benchmarks_sim_table.generate(a, a.write_doc)
    new, old = {}, {}
    for pattern in GROUPS:
        new.update(run(a.bench, pattern, a.repetitions))
        if a.baseline:
            old.update(run(a.baseline, pattern, a.repetitions, optional=True))
    kernel = next((b.get("label") for b in new.values() if b.get("label")), None)
    lines = [f"Generated by `bench/benchmarks_table.py{' --baseline ...' if a.baseline else ''} --write-doc`: "
             f"median CPU time of {a.repetitions} repetitions"
             + (f"; SAD kernel `{kernel}`" if kernel else "") + ".", ""]
    head = "| Benchmark | Measured | Unit | Target | Met? |"
    if a.baseline:
        head = "| Benchmark | Before | Measured | Unit | Speed-up | Target | Met? |"
    lines += [head, "|" + "---|" * (head.count("|") - 1)]
    for label, name, kind, unit, target, lower in ROWS:
        v = value(new.get(name), kind, unit)
        if v is None:
            continue
        met = "-" if target is None else ("yes" if (v <= target if lower else v >= target) else "no")
        tgt = "-" if target is None else (f"<= {target:,}" if lower else f">= {target:,}")
        if a.baseline:
            o = value(old.get(name), kind, unit)
            speed = None if o is None else (o / v if lower else v / o)
            lines.append(f"| {label} | {fmt(o)} | {fmt(v)} | {unit} | "
                         f"{'-' if speed is None else f'{speed:.2f}x'} | {tgt} | {met} |")
        else:
            lines.append(f"| {label} | {fmt(v)} | {unit} | {tgt} | {met} |")
    for name in ("BM_CoreParkStream/odometry:1",):
        b = new.get(name)
        if b:
            lines += ["", f"Park stream: {int(b['templates'])} templates, {int(b['experiences'])} experiences, "
                          f"{int(b['links'])} links after 675 frames."]
    table = "\n".join(lines)
    if not a.write_doc:
        print(table)
        return
    benchmarks_sim_table.write_doc(pathlib.Path(a.doc), table, BEGIN, END)


if __name__ == "__main__":
    main()
