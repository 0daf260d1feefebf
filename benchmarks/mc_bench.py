"""Monte Carlo throughput: N replicates of the default simulated dataset on 2 cores.

    python benchmarks/mc_bench.py [N]        # default 100; target <= 5 minutes

Runs the pipeline's own monte_carlo rule (and what it needs) in a scratch copy of the
workflow, and prints the replicate time its batch jobs log and the wall time.
"""
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]


def main(n: int = 100) -> None:
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        for item in ("Snakefile", "workflow", "scripts", "notebooks", "profiles", "config"):
            src = ROOT / item
            (shutil.copytree if src.is_dir() else shutil.copy)(src, d / item)
        cfg = yaml.safe_load((ROOT / "config.yaml").read_text())
        cfg["monte_carlo"] = {"replicates": n, "first_seed": 1}
        (d / "config.yaml").write_text(yaml.safe_dump(cfg))
        target = "results/adis16488-sim/tables/monte_carlo_summary.csv"
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "snakemake", "--cores", "2", target], cwd=d,
                       check=True, capture_output=True)
        wall = time.perf_counter() - t0
        # one log per batch job: "seeds a-b in X s"
        batches = [re.search(r"seeds (\d+)-(\d+) in ([\d.]+) s", p.read_text())
                   for p in sorted((d / "logs/adis16488-sim").glob("monte_carlo_batch_*.log"))]
        reps = sum(int(m.group(2)) - int(m.group(1)) + 1 for m in batches)
        busy = sum(float(m.group(3)) for m in batches)
        print(f"monte carlo: {reps} replicates in {len(batches)} batch jobs, {busy:.1f} s of "
              f"replicate time ({busy / reps:.2f} s each); snakemake wall {wall:.1f} s on 2 cores "
              "including the simulator calibration and the model stages")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 100)
