"""The synthetic motion rig of tests/motion_rig.py against its truth: per run the fitted
delay, scale and bias, and the binned V(w) before and after the alignment.

    python benchmarks/motion_rig.py            # 3 runs of 60 s at 100 Hz, bins of 25 deg/s
    python benchmarks/motion_rig.py --seed 7 --duration 120

The package functions of the calibration and variance stages
(``calibration.fit_calibration_delay``, ``variance.motion_residual_variance``) on records
with a known delay, scale, bias and V(w). Figures only; nothing is asserted.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from motion_rig import BIAS, DELAY_S, FS, SCALE, motion_log, profiles, true_var_dps2  # noqa: E402

from gyroakf.io import calibration
from gyroakf.noise import variance  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seed", type=int, default=2026)
    ap.add_argument("--duration", type=float, default=60.0, help="s per run")
    ap.add_argument("--bin", type=float, default=25.0, help="bin width, deg/s")
    a = ap.parse_args()
    rng = np.random.default_rng(a.seed)
    runs = [motion_log(p, rng, a.duration) for p in profiles()]
    logs = [(g, calibration.reference_to_dps(e, "rpm", -1)) for _, g, e, _ in runs]
    print(f"truth: delay {1e3 * DELAY_S:.2f} ms (gyro lags), scale {SCALE}, bias {BIAS} deg/s, sign +1")
    print(f"{'run':>4} {'delay (ms)':>16} {'scale':>20} {'bias (deg/s)':>18} {'sign':>4} "
          f"{'scale, no delay':>16} {'bias, no delay':>15}")
    for k, (g, ref) in enumerate(logs):
        c = calibration.fit_calibration_delay(g, ref, FS)
        c0 = calibration.fit_calibration(g, ref)
        print(f"{k:>4} {c['delay_ms']:8.3f} +- {c['delay_se_ms']:.3f} {c['scale']:11.5f} +- "
              f"{c['scale_se']:.5f} {c['bias_dps']:9.4f} +- {c['bias_se_dps']:.4f} {c['sign']:>+4d} "
              f"{c0['scale']:16.5f} {c0['bias_dps']:15.4f}")
    rows = variance.motion_residual_variance(logs, FS, a.bin, 200, 0.1)["rows"]
    w = np.concatenate([r[3] for r in runs])
    j = np.round(w / a.bin)
    print("\nbinned V(w), (deg/s)^2; truth = mean true V over the bin's samples")
    print(f"{'rate':>6} {'n':>6} {'truth':>8} {'aligned':>18} {'z':>6} {'unaligned':>10} {'x truth':>8} "
          f"{'share':>6}")
    inside = 0
    for r in rows:
        t = float(true_var_dps2(w[j == r["rate_dps"] / a.bin]).mean())
        z = (r["var_dps2"] - t) / r["var_se_dps2"]
        inside += abs(z) < 2
        print(f"{r['rate_dps']:6g} {r['n']:6d} {t:8.4f} {r['var_dps2']:9.4f} +- {r['var_se_dps2']:.4f} "
              f"{z:6.2f} {r['var_unaligned_dps2']:10.4f} {r['var_unaligned_dps2'] / t:8.1f} "
              f"{100 * r['rate_of_change_share']:5.1f}%")
    print(f"\n{inside} of {len(rows)} bins within 2 SE of the truth after alignment")


if __name__ == "__main__":
    main()
