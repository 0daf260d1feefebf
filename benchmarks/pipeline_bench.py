"""The whole pipeline from nothing, this checkout against a baseline commit, side by side.

    python benchmarks/pipeline_bench.py                    # baseline c1bc75c (main before #13)
    python benchmarks/pipeline_bench.py --baseline HEAD~3  # any commit
    python benchmarks/pipeline_bench.py --real             # also the measured datasets (make real)
    python benchmarks/pipeline_bench.py --baseline HEAD~3 --paired   # and both at once, a core each
    python benchmarks/pipeline_bench.py --suite            # and `make test` against the baseline's run

Each tree (the working tree's files as they are now, and ``git archive`` of the baseline)
is unpacked into its own temporary directory and run there with an empty numba cache: a tree
that has ``gyroakf compile`` first runs it, as ``make``'s install step does (timed on its
own, and added to the fresh run in a line of its own), then a fresh ``snakemake --cores N``
(no results, no ``.snakemake``; the kernels it still compiled are counted), then a no-op run.
The tree's own ``src`` goes ahead of the editable install on PYTHONPATH, and the ``gyroakf``
each run imports is printed, so the baseline runs the baseline's package.
Printed: the walls, the speed-up ratios, every job of each run with its wall and CPU time
(from the rules' Snakemake benchmark files), sorted, and every number of the reproduction
tables (``reproduction.csv``) that differs between the two runs, with the Monte Carlo and
bootstrap intervals that bear on it. With ``--paired``, two more fresh copies then run at
the same time with one core each, so that both see the same machine: on a shared machine
whose speed drifts during a run, their CPU times compare where consecutive runs do not
(for two trees of similar cost; once the faster one ends, the other runs alone). With
``--suite``, right after the baseline's runs, the test suite as ``make test`` runs it on a
fresh machine: in another unpacked copy of this checkout with an empty numba cache,
``gyroakf compile`` then ``pytest -q -n N`` (the measured datasets beside it, as in CI),
its wall printed as a fraction of the baseline's fresh default run. Figures only; nothing
is asserted.
"""
from __future__ import annotations

import argparse
import csv
import io
import os
import resource
import signal
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
REAL = ROOT.parent / "shared" / "data" / "real"


def unpack_worktree(dest: Path) -> None:
    """The checkout's tracked and untracked (not ignored) files, as they are on disk (links as links)."""
    files = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                           cwd=ROOT, capture_output=True, check=True).stdout.split(b"\0")
    for f in filter(None, files):
        src, out = ROOT / f.decode(), dest / f.decode()
        if src.is_symlink():  # src/gyroakf/data/schemas, a link to workflow/schemas, as git keeps it
            out.parent.mkdir(parents=True, exist_ok=True)
            out.symlink_to(os.readlink(src))
        elif src.is_file():
            out.parent.mkdir(parents=True, exist_ok=True)
            out.write_bytes(src.read_bytes())


def unpack_commit(commit: str, dest: Path) -> None:
    data = subprocess.run(["git", "archive", "--format=tar", commit], cwd=ROOT,
                          capture_output=True, check=True).stdout
    with tarfile.open(fileobj=io.BytesIO(data)) as tar:
        tar.extractall(dest, filter="data")


def environment(tree: Path) -> dict:
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}:{os.environ['PATH']}",
               PYTHONPATH=f"{tree / 'src'}:{os.environ.get('PYTHONPATH', '')}".rstrip(":"),
               NUMBA_CACHE_DIR=str(tree / ".numba-cache"))
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


def imported_package(tree: Path, env: dict) -> str:
    return subprocess.run([sys.executable, "-c", "import gyroakf; print(gyroakf.__file__)"],
                          cwd=tree, env=env, capture_output=True, text=True, check=True).stdout.strip()


def cpu_children() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def snakemake(tree: Path, env: dict, cores: int, extra: list[str]) -> tuple[float, float]:
    """(wall, CPU seconds of every process of the run): CPU time is what a busy machine
    inflates least."""
    t0, c0 = time.perf_counter(), cpu_children()
    p = subprocess.run([sys.executable, "-m", "snakemake", "--cores", str(cores), *extra],
                       cwd=tree, env=env, capture_output=True, text=True)
    wall, cpu = time.perf_counter() - t0, cpu_children() - c0
    if p.returncode != 0:
        sys.exit(f"snakemake failed in {tree}:\n{p.stderr[-3000:]}")
    return wall, cpu


def install_compile(tree: Path, env: dict, cores: int) -> tuple[float, float] | None:
    """(wall, CPU) of ``gyroakf compile``, as ``make``'s install step runs it, in a tree that
    has the command (None for one that has not: its kernels compile during the run)."""
    if not (tree / "src/gyroakf/cli/compile.py").exists():
        return None
    t0, c0 = time.perf_counter(), cpu_children()
    p = subprocess.run([sys.executable, "-m", "gyroakf", "compile", "--processes", str(cores)],
                       cwd=tree, env=env, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"gyroakf compile failed in {tree}:\n{p.stderr[-3000:]}")
    return time.perf_counter() - t0, cpu_children() - c0


def suite(copy: Path, cores: int) -> tuple[tuple[float, float], float, float, str]:
    """``make test`` after a fresh install in ``copy`` (an unpacked tree, empty numba cache):
    (the compile's wall and CPU, the suite's wall, its CPU, pytest's last line)."""
    (copy.parent / "shared").symlink_to(REAL.parents[1])  # ../shared, where CI has it
    env = environment(copy)
    compiled = install_compile(copy, env, cores)
    t0, c0 = time.perf_counter(), cpu_children()
    p = subprocess.run([sys.executable, "-m", "pytest", "-q", "-n", str(cores), "-p", "no:cacheprovider"],
                       cwd=copy, env=env, capture_output=True, text=True)
    wall, cpu = time.perf_counter() - t0, cpu_children() - c0
    if p.returncode != 0:
        sys.exit(f"the suite failed in {copy}:\n{p.stdout[-3000:]}")
    return compiled, wall, cpu, p.stdout.strip().splitlines()[-1]


def cached_kernels(env: dict) -> int:
    """How many compiled kernels numba's cache holds (a file each signature's machine code:
    a function's index file lists all of them), to tell whether a run compiled any."""
    return sum(1 for _ in Path(env["NUMBA_CACHE_DIR"]).rglob("*.nbc"))


def paired_runs(copies: dict[str, Path], extra: list[str]) -> dict[str, tuple[float, float]]:
    """(wall, CPU) of a fresh run in each of ``copies`` (unpacked trees), all started together
    with one core each. CPU from wait4: the run's own and that of the processes it reaped."""
    procs = {}
    for name, copy in copies.items():
        with open(copy / "paired_run.log", "w") as log:
            procs[name] = (time.perf_counter(), subprocess.Popen(
                [sys.executable, "-m", "snakemake", "--cores", "1", *extra], cwd=copy,
                env=environment(copy), stdout=log, stderr=subprocess.STDOUT, start_new_session=True))
    out, by_pid = {}, {p.pid: name for name, (_, p) in procs.items()}
    while by_pid:  # in the order they end, so that each wall is its own
        pid, status, usage = os.wait4(-1, 0)
        if pid not in by_pid:
            continue
        name = by_pid.pop(pid)
        t0, p = procs[name]
        out[name] = (time.perf_counter() - t0, usage.ru_utime + usage.ru_stime)
        p.returncode = os.waitstatus_to_exitcode(status)
        if p.returncode != 0:
            for other in by_pid:  # not left running behind the error, nor its jobs
                os.killpg(other, signal.SIGTERM)
            log = (copies[name] / "paired_run.log").read_text()
            sys.exit(f"snakemake failed in {copies[name]}:\n{log[-3000:]}")
    return out


def speed_reference() -> tuple[float, float]:
    """(CPU, wall) seconds of a fixed workload (a Python loop, FFTs and sorts of 2 M samples),
    timed before and after each fresh run: the machine's speed at that moment, to read the
    run's figures against. On this shared 2-core machine the CPU figure alone has ranged from
    1.5 to 3.05 s within a session; a wall well above it means other load."""
    import numpy as np

    t, w = time.process_time(), time.perf_counter()
    s = 0
    for i in range(3_000_000):
        s += i * i % 7
    a = np.random.default_rng(0).normal(size=2_000_000)
    for _ in range(20):
        np.fft.rfft(a)
        np.sort(a)
    return time.process_time() - t, time.perf_counter() - w


def job_times(tree: Path) -> list[tuple[float, float, str]]:
    """(wall s, CPU s, job) of every job of the run, from the rules' Snakemake benchmark
    files, slowest first. A job the job server ran has its exact CPU (wait4); one that ran as a
    process of its own (the first jobs of a run) Snakemake samples, so under a second it reads 0."""
    rows = []
    for f in (tree / "benchmarks" / "results").rglob("*.tsv"):
        with open(f) as fh:
            for rec in csv.DictReader(fh, delimiter="\t"):
                rows.append((float(rec["s"]), float(rec["cpu_time"]),
                             str(f.relative_to(tree / "benchmarks" / "results").with_suffix(""))))
    return sorted(rows, reverse=True)


def read_table(path: Path) -> list[dict]:
    if not path.exists():
        return []
    with open(path) as fh:
        return list(csv.DictReader(fh))


def as_float(s) -> float:
    try:
        return float(s)
    except (TypeError, ValueError):
        return float("nan")


def compare_reports(a: Path, b: Path) -> None:
    """Reproduction numbers of run a (this checkout) against run b (baseline), per dataset,
    with the Monte Carlo intervals (monte_carlo_summary.csv) and the Allan bootstrap
    intervals (allan_noise_terms.csv) of both runs beside them."""
    for ds_dir in sorted((a / "results").iterdir()):
        if not (ds_dir / "tables/reproduction.csv").exists():
            continue
        ds = ds_dir.name
        new, old = (read_table(r / "results" / ds / "tables/reproduction.csv") for r in (a, b))
        if not old:
            print(f"\n{ds}: no baseline reproduction table")
            continue
        key = [c for c in new[0] if c in ("section", "quantity", "item", "model_source", "metric")
               and c in old[0]]
        cols = [c for c in ("ours", "ours_paper_model") if c in new[0] and c in old[0]]
        idx = {tuple(r[c] for c in key): r for r in old}
        same = changed = 0
        print(f"\n{ds}: reproduction.csv, {len(new)} rows (keys {', '.join(key)}; columns {', '.join(cols)})")
        for r in new:
            o = idx.get(tuple(r[c] for c in key))
            if o is None:
                print(f"  new row: {' / '.join(r[c] for c in key)}")
                continue
            for col in cols:
                x, y = as_float(r[col]), as_float(o[col])
                if r[col] == o[col] or x == y or abs(x - y) <= 1e-9 * max(abs(x), abs(y)):
                    same += 1
                    continue
                changed += 1
                print(f"  {' / '.join(r[c] for c in key)} [{col}]: {o[col]} -> {r[col]}")
        print(f"  identical: {same}, changed: {changed}")
        for name, label in (("monte_carlo_summary.csv", "quantity"), ("allan_noise_terms.csv", None)):
            new_t, old_t = (read_table(r / "results" / ds / "tables" / name) for r in (a, b))
            if not new_t or not old_t:
                continue
            cols = [label] if label else [c for c in ("series", "method", "term") if c in new_t[0]]
            idx = {tuple(r[c] for c in cols): r for r in old_t}
            print(f"  {name}: value [lo, hi] this checkout | baseline; '!' = an estimate outside "
                  "the other run's interval")
            for r in new_t:
                o = idx.get(tuple(r[c] for c in cols))
                if o is None:
                    continue
                v = "mean" if "mean" in r else "value"
                xv, ov = as_float(r[v]), as_float(o[v])
                lo_n, hi_n, lo_o, hi_o = (as_float(t[k]) for t in (r, o) for k in ("lo", "hi"))
                out = (not lo_o <= xv <= hi_o or not lo_n <= ov <= hi_n) if xv == xv and ov == ov \
                    and lo_o == lo_o else False
                print(f"   {'!' if out else ' '} {' / '.join(r[c] for c in cols):38s} "
                      f"{xv:10.4g} [{lo_n:9.4g}, {hi_n:9.4g}] | {ov:10.4g} [{lo_o:9.4g}, {hi_o:9.4g}]")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--baseline", default="c1bc75c", help="commit to compare with (default c1bc75c)")
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--real", action="store_true", help="also run config/real.yaml (make real)")
    ap.add_argument("--keep", action="store_true", help="keep the temporary directories")
    ap.add_argument("--paired", action="store_true",
                    help="also run both trees at the same time, one core each (their CPU compares)")
    ap.add_argument("--suite", action="store_true",
                    help="also time `make test` in a fresh copy, against the baseline's fresh run")
    args = ap.parse_args()
    base = tempfile.mkdtemp(prefix="pipeline-bench-")
    trees = {"this checkout": Path(base) / "current", f"baseline {args.baseline}": Path(base) / "baseline"}
    for name, tree in trees.items():
        tree.mkdir()
        unpack_worktree(tree) if name == "this checkout" else unpack_commit(args.baseline, tree)
    runs = [("default config", [])]
    if args.real:
        runs.append(("config/real.yaml", ["--configfile", "config/real.yaml",
                                          "--config", f"data_roots={{real: {REAL}}}"]))
    walls, compiled = {}, {}
    for name, tree in trees.items():
        env = environment(tree)
        print(f"{name}: {tree}, imports {imported_package(tree, env)}", flush=True)
        compiled[name] = install_compile(tree, env, args.cores)
        if compiled[name]:
            print(f"  gyroakf compile (make's install step): {compiled[name][0]:.1f} s wall "
                  f"({compiled[name][1]:.1f} s CPU), {cached_kernels(env)} kernels cached", flush=True)
        for label, extra in runs:
            before = speed_reference()
            kernels = cached_kernels(env)
            fresh = snakemake(tree, env, args.cores, extra)
            after = speed_reference()
            noop = snakemake(tree, env, args.cores, extra)
            walls[name, label] = (fresh, noop)
            print(f"  {label}: fresh {fresh[0]:6.1f} s wall ({fresh[1]:6.1f} s CPU), "
                  f"no-op {noop[0]:5.2f} s wall ({noop[1]:5.2f} s CPU); kernels the run compiled: "
                  f"{cached_kernels(env) - kernels}; speed reference "
                  f"{before[0]:.2f} s CPU ({before[1]:.2f} s wall) before, {after[0]:.2f} s "
                  f"({after[1]:.2f} s) after (smaller is faster)", flush=True)
    (cur, cur_tree), (bl, bl_tree) = trees.items()
    if args.suite:
        copy = Path(base) / "suite" / "main"
        copy.mkdir(parents=True)
        unpack_worktree(copy)
        before = speed_reference()
        (c_wall, c_cpu), wall, cpu, last = suite(copy, args.cores)
        after = speed_reference()
        ref = walls[bl, "default config"][0][0]
        print(f"\nmake test in a fresh copy: gyroakf compile {c_wall:.1f} s wall ({c_cpu:.1f} s CPU), then "
              f"pytest {wall:.1f} s wall ({cpu:.1f} s CPU): {last}; {wall / ref:.2f} of {bl}'s fresh default "
              f"run ({(wall + c_wall) / ref:.2f} with the compile); speed reference {before[0]:.2f} s CPU "
              f"before, {after[0]:.2f} s after", flush=True)
    print(f"\n{'run':30s} {'this checkout':>14s} {'baseline':>10s} {'speed-up':>9s}")
    for label, _ in runs:
        for i, kind in enumerate(("fresh", "no-op")):
            for j, what in enumerate(("wall", "CPU")):
                a, b = walls[cur, label][i][j], walls[bl, label][i][j]
                print(f"{label + ' ' + kind + ' ' + what:30s} {a:12.2f} s {b:8.2f} s {b / a:8.1f}x")
        if compiled[cur] and not compiled[bl]:  # the install's compile counted in, as a first run pays it
            for j, what in enumerate(("wall", "CPU")):
                a, b = compiled[cur][j] + walls[cur, label][0][j], walls[bl, label][0][j]
                print(f"{label + ' compile+fresh ' + what:30s} {a:12.2f} s {b:8.2f} s {b / a:8.1f}x")
    for name, tree in trees.items():
        jobs = job_times(tree)
        print(f"\nevery job, {name} (benchmark files of the last fresh run: {len(jobs)} jobs, "
              f"{sum(j[0] for j in jobs):.1f} s wall, {sum(j[1] for j in jobs):.1f} s CPU in all)")
        print(f"  {'wall s':>7s} {'CPU s':>7s}  job")
        for wall, cpu, job in jobs:
            print(f"  {wall:7.2f} {cpu:7.2f}  {job}")
    compare_reports(cur_tree, bl_tree)
    if args.paired:
        for k, (label, extra) in enumerate(runs):
            copies = {name: Path(base) / f"paired-{k}-{i}" for i, name in enumerate(trees)}
            for name, copy in copies.items():
                copy.mkdir()
                unpack_worktree(copy) if name == cur else unpack_commit(args.baseline, copy)
            before = speed_reference()
            r = paired_runs(copies, extra)
            after = speed_reference()
            (wa, ca), (wb, cb) = r[cur], r[bl]
            print(f"\npaired, {label}, fresh, both at once with one core each: this checkout "
                  f"{ca:.1f} s CPU ({wa:.1f} s wall), {bl} {cb:.1f} s CPU ({wb:.1f} s wall), "
                  f"CPU ratio {cb / ca:.3f}; speed reference {before[0]:.2f} s CPU before, "
                  f"{after[0]:.2f} s after", flush=True)
    print(f"\n{os.cpu_count()} CPUs; load average at the end {os.getloadavg()[0]:.1f} "
          "(a loaded machine inflates every figure)")
    if not args.keep:
        subprocess.run(["rm", "-rf", base], check=False)
    else:
        print(f"kept {base}")


if __name__ == "__main__":
    main()
