"""The data checks of one log, the same at every entry point: the pipeline's ingest, ``gyroakf
characterize``, ``gyroakf filter`` and (re-told from the ingested file) the notebooks.

:func:`check_log` runs every check and returns the warnings, each one line naming the file,
where (line or sample, and time) and how big, with the number the fault moves as it would be
without it where that can be computed. Each detector is a function of the numbers only.

Every threshold is a false-alarm level, not a tuned constant: a clean log (Gaussian noise,
white or coloured) is named by a detector with a chance of at most :data:`ALPHA`, Bonferroni
over the places it looks at. Scales are taken from the log itself, robustly (the MAD of
block-to-block differences), so that flicker noise and a rate random walk, which are the
sensor, widen the thresholds and a fault (one step, one stuck run) does not.

What each detector looks for (``kind`` is the word its warning carries)::

    burst      outliers beyond the Bonferroni level of the samples around a slow local level,
               which the spike detector (glitches of at most 2 values) leaves: clusters of them.
               When ``despike_sigma`` is set, on the log as despiking leaves it.
    stuck      a run of one value longer than the log's own chance of repeating a value (from
               its quantisation and sample-and-hold) explains at ``ALPHA``: geometric run lengths.
    saturat    a stuck run at the log's extreme value: the sensor's range.
    step       a bias step: a jump of the block means beyond the log's block-to-block spread.
    noise      the white-noise level changing part-way: a CUSUM of the per-block log-variance of
               the first differences, against the Kolmogorov bound of a Brownian bridge.
    drift      a trend over a constant-rate log, significant against the block means' spread
               (Newey-West) and moving the log's variance beyond its own sampling error.

Steps, the noise level and drifts presuppose a constant rate (``kind`` 'constant' or 'long';
a drift only 'constant': over a long static log it is the rate-ramp term the Allan analysis
measures); the others run on every log.
"""

from __future__ import annotations

import math
from statistics import NormalDist

import numpy as np

from gyroakf.common.errors import DataError
from gyroakf.common.units import STANDARD_GRAVITY_MS2

from . import quality as qy
from .calibration import hac_covariance, newey_west_lags
from .ingest import despike
from .manifest import noise_level_warning
from .quality import robust_sd, set_aside, white_noise_sd

ALPHA = 1e-4  # per detector and log: the chance that a clean log is named
STATIONARY = ("constant", "long")
N_BLOCKS = 200  # block means for the step test: fine enough to place a step, long enough to average
MIN_BLOCK = 5
# A white-noise level that changes by less than this share is within what a MEMS gyro's noise
# does over its temperature range (the measured ADIS16405 logs wander by 2-3 % between
# blocks of 100 s), and moves Table 1's variance by less than its printed digit: with 10^6
# samples such a change is significant, but no fault.
NOISE_CHANGE_MIN = 0.1
MAD_EFFICIENCY = 0.37  # the MAD's variance efficiency for Gaussian samples
GYRO_UNITS = ("dps", "rps")
SENSOR_UNIT_LABEL = {"dps": "deg/s", "rps": "rad/s", "ms2": "m/s^2", "g": "g"}
GRAVITY = {"ms2": STANDARD_GRAVITY_MS2, "g": 1.0}  # 1 g in each accelerometer unit


def z_level(alpha: float, tests: int = 1) -> float:
    """Two-sided Gaussian quantile at ``alpha`` Bonferroni-split over ``tests`` tests."""
    return NormalDist().inv_cdf(1.0 - alpha / (2.0 * max(tests, 1)))


def t_level(alpha: float, tests: int, n_scale: int) -> float:
    """As :func:`z_level` for a statistic divided by a scale that :func:`quality.robust_sd`
    estimated from ``n_scale`` values of the same log: Student's t with the MAD's
    equivalent degrees of freedom (its Gaussian efficiency, 37 %, times n), so that the
    scale's own error (8 % for 200 blocks) does not raise the false-alarm rate. The quantile
    is scipy.special's inverse of the t distribution (what ``scipy.stats.t.isf`` returns,
    tested), without scipy.stats' import: 1.4 s of every ingest job."""
    from scipy.special import stdtrit

    return -float(stdtrit(max(1.0, MAD_EFFICIENCY * n_scale), alpha / (2.0 * max(tests, 1))))


def _blocks(y: np.ndarray, n_blocks: int) -> tuple[np.ndarray, int]:
    """(block means, block length) of ``n_blocks`` equal blocks (the tail left over dropped)."""
    b = max(MIN_BLOCK, y.size // n_blocks)
    m = y.size // b
    return y[:m * b].reshape(m, b).mean(axis=1), b


def _running_median(x: np.ndarray, half: int) -> np.ndarray:
    pad = np.pad(x, half, mode="reflect")
    return np.median(np.lib.stride_tricks.sliding_window_view(pad, 2 * half + 1), axis=1)


def _runs(y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(first index, length) of every run of equal consecutive values."""
    starts = np.r_[0, qy.change_indices(y)]
    return starts, np.diff(np.r_[starts, y.size])


def _var_without(y: np.ndarray, a: int, b: int) -> tuple[float, float]:
    """(variance of y, variance with samples a..b-1 left out)."""
    rest = np.r_[y[:a], y[b:]]
    return float(np.var(y, ddof=1)), float(np.var(rest, ddof=1)) if rest.size > 1 else np.nan


def bursts(noise_dps: np.ndarray, alpha: float = ALPHA, gap: int = 100) -> list[dict]:
    """Clusters of outliers: samples beyond the Bonferroni level (over all samples) of the
    robust sigma around a slow level (the median of blocks of ``gap`` samples), two or more
    within ``gap`` samples of each other; one dict per cluster (start, stop, outliers,
    peak_dps)."""
    y = np.asarray(noise_dps, dtype=float)
    if y.size < 4 * gap:
        return []
    m = y.size // gap
    med = np.median(y[:m * gap].reshape(m, gap), axis=1)
    level = np.interp(np.arange(y.size), (np.arange(m) + 0.5) * gap, med)
    r = y - level
    sd = robust_sd(r)
    if not sd > 0:
        return []
    out = np.flatnonzero(np.abs(r) > z_level(alpha, y.size) * sd)
    if out.size < 2:
        return []
    cuts = np.flatnonzero(np.diff(out) > gap) + 1
    found = []
    for c in np.split(out, cuts):
        if c.size >= 2:
            found.append({"start": int(c[0]), "stop": int(c[-1]) + 1, "outliers": int(c.size),
                          "peak_dps": float(np.max(np.abs(r[c]))), "sd_dps": sd})
    return found


def stuck_runs(rate_dps: np.ndarray, hold: int = 1, alpha: float = ALPHA) -> list[dict]:
    """Runs of one value longer than chance: with p the share of sensor updates (``hold``
    logged samples each) that repeat the value before them, measured on the log less its
    longest run (at least 3 in the log's updates, the rule of three, when none repeats),
    a run of L updates has the chance p^(L-1); a run is named when that, times the number
    of runs, is below ``alpha``. One dict per run (start, stop, value, threshold)."""
    y = np.asarray(rate_dps, dtype=float)
    starts, lengths = _runs(y)
    if starts.size < 20:
        return []
    updates = lengths / hold
    rest = np.sort(updates)[:-1]
    n_up = y.size / hold
    p = max(float(np.sum(np.maximum(rest - 1, 0)) / max(np.sum(rest), 1.0)), 3.0 / n_up)
    if p >= 1:
        return []
    limit = 1.0 + math.log(alpha / starts.size) / math.log(p)
    long_runs = np.flatnonzero(updates > limit)  # a few among up to a million runs
    return [{"start": int(starts[i]), "stop": int(starts[i] + lengths[i]), "value": float(y[starts[i]]),
             "limit": limit * hold} for i in long_runs]


def bias_steps(rate_dps: np.ndarray, alpha: float = ALPHA, n_blocks: int = N_BLOCKS,
               exclude: np.ndarray | None = None) -> list[dict]:
    """Bias steps: block means (``n_blocks`` of them) whose lag-2 difference departs
    from its neighbours' running median (which follows a smooth drift) by more than the
    Bonferroni level of the differences' robust spread (the log's own noise at the block
    length, flicker and random walk included). Placed at the CUSUM maximum inside the
    blocks; the size is the difference of the means of three blocks each side. Blocks with
    an ``exclude``-d sample (a stuck run) are not tested."""
    y = np.asarray(rate_dps, dtype=float)
    m, b = _blocks(y, n_blocks)
    if m.size < 20:
        return []
    bad = np.zeros(m.size, bool) if exclude is None else exclude[:m.size * b].reshape(m.size, b).any(1)
    # m[j + 1] - m[j - 1] holds the whole of a step inside block j or at either of its ends
    d = m[2:] - m[:-2]
    dev = d - _running_median(d, 5)
    ok = ~(bad[2:] | bad[:-2])
    sd = robust_sd(dev[ok])
    if not sd > 0:
        return []
    z = t_level(alpha, int(ok.sum()), int(ok.sum()))
    hit = np.zeros(m.size, bool)  # hit[j]: a step in block j or at its ends
    hit[np.flatnonzero(ok & (np.abs(dev) > z * sd)) + 1] = True
    found = []
    for group in np.split(np.flatnonzero(hit), np.flatnonzero(np.diff(np.flatnonzero(hit)) > 3) + 1):
        if not group.size:
            continue
        a, c = max(0, group[0] - 2) * b, min(m.size, group[-1] + 1) * b
        seg = y[a:c]
        k = a + int(np.argmax(np.abs(np.cumsum(seg - seg.mean())))) + 1
        w = 3 * b
        before, after = y[max(0, k - w):k], y[k:k + w]
        if before.size and after.size:
            found.append({"at": k, "size_dps": float(after.mean() - before.mean())})
    return found


def noise_change(rate_dps: np.ndarray, alpha: float = ALPHA, n_blocks: int = 100,
                 exclude: np.ndarray | None = None) -> dict | None:
    """A change of the white-noise level part-way: the CUSUM of the blocks' log-variance of
    first differences (blind to the mean and to slow motion), scaled by its spread from
    successive blocks, beyond the Kolmogorov bound c with 2 exp(-2 c^2) = ``alpha``. Returns
    {at, sd_before_dps, sd_after_dps} at the CUSUM maximum when the white-noise variance
    changes there by :data:`NOISE_CHANGE_MIN` or more, else None."""
    y = np.asarray(rate_dps, dtype=float)
    d = np.diff(y)
    b = max(20, d.size // n_blocks)
    m = d.size // b
    if m < 10:
        return None
    v = np.var(d[:m * b].reshape(m, b), axis=1)
    keep = v > 0
    if exclude is not None:
        keep &= ~exclude[1:m * b + 1].reshape(m, b).any(1)
    idx = np.flatnonzero(keep)
    if idx.size < 10:
        return None
    lv = np.log(v[idx])
    sd = robust_sd(np.diff(lv)) / math.sqrt(2.0)
    if not sd > 0:
        return None
    s = np.cumsum(lv - lv.mean()) / (sd * math.sqrt(lv.size))
    j = int(np.argmax(np.abs(s[:-1])))
    if abs(s[j]) < math.sqrt(-0.5 * math.log(alpha / 2.0)):
        return None
    at = (idx[j] + 1) * b + 1
    before, after = np.var(d[:at - 1]), np.var(d[at - 1:])
    if abs(math.log(before / after)) < math.log1p(NOISE_CHANGE_MIN):
        return None
    return {"at": int(at), "sd_before_dps": math.sqrt(before / 2), "sd_after_dps": math.sqrt(after / 2)}


def drift(rate_dps: np.ndarray, fs_hz: float, alpha: float = ALPHA, n_blocks: int = 50) -> dict | None:
    """A linear trend of a constant-rate log: the slope of the block means, its t statistic
    with the Newey-West standard error of those means beyond the two-sided Gaussian level at
    ``alpha``, and the variance it adds beyond that level times the variance's own sampling
    error sqrt(2 / n). Returns {slope_dps_per_s, total_dps, var_dps2, var_detrended_dps2}."""
    y = np.asarray(rate_dps, dtype=float)
    m, b = _blocks(y, n_blocks)
    if m.size < 10:
        return None
    t = (np.arange(m.size) + 0.5) * b / fs_hz
    X = np.column_stack([np.ones(m.size), t - t.mean()])
    coef, *_ = np.linalg.lstsq(X, m, rcond=None)
    se = math.sqrt(hac_covariance(X, m - X @ coef, newey_west_lags(m.size))[1, 1])
    z = z_level(alpha)
    if not abs(coef[1]) > z * se:
        return None
    tt = np.arange(y.size) / fs_hz
    var, flat = float(np.var(y, ddof=1)), float(np.var(y - coef[1] * tt, ddof=1))
    if not material(var, flat, y.size, alpha):
        return None
    return {"slope_dps_per_s": float(coef[1]), "total_dps": float(coef[1] * y.size / fs_hz),
            "var_dps2": var, "var_detrended_dps2": flat}


def material(var_dps2: float, var_without_dps2: float, n: int, alpha: float = ALPHA) -> bool:
    """Whether leaving a fault out moves a log's variance (Table 1's number) by more than
    its own sampling error, sqrt(2 / n) of it, at the Gaussian level of ``alpha``: below that
    the fault changes no number the log gives, however significant it is."""
    return abs(var_dps2 - var_without_dps2) > z_level(alpha) * math.sqrt(2.0 / n) * var_without_dps2


def _where(place, t_s, k: int) -> str:
    return f"{place(k)} (t = {t_s[min(k, t_s.size - 1)]:.6g} s)"


def check_log(source, rate_dps: np.ndarray, t_s: np.ndarray, fs_hz: float, unit: str, kind: str,
              place, noise_dps: np.ndarray | None = None, keep_out: np.ndarray | None = None,
              despike_sigma: float = 0.0) -> dict:
    """Every data check of one log; {'warnings': [one line each], 'spikes': indices,
    'quality': :func:`quality.quality_row`, 'despiked': :func:`ingest.despike` of the noise
    with ``despike_sigma`` (cleaned copy, indices; None without), for the caller to keep}.

    ``rate_dps`` the gyro as read (inside its window); ``noise_dps`` a motion log's residual
    against its reference (else the rate itself is the noise); ``kind`` 'constant', 'long'
    (a static or constant-rate record) or anything else (motion, or not known: ``filter``);
    ``place(k)`` names sample k in the file (:func:`readers.sample_place`); ``keep_out``
    samples where no spike is looked for; ``despike_sigma`` as the manifest's (the burst
    check then sees the log as despiking leaves it).
    """
    y = np.asarray(rate_dps, dtype=float)
    noise = y if noise_dps is None else np.asarray(noise_dps, dtype=float)
    warn = []
    glitches = qy.spike_indices(noise, keep_out=keep_out)
    checked = set_aside(noise, glitches)
    q = qy.quality_row(t_s, checked if noise_dps is None else set_aside(y, glitches), fs_hz,
                       noise_dps=checked)
    warn += qy.quality_warnings(q, source)
    if glitches.size and not despike_sigma:
        k = int(glitches[0])
        where = "in this log" if noise_dps is None else "in its residual against the reference"
        warn.append(f"{source}: {place(k)}: {y[k]:.6g} deg/s "
                    f"({noise[k] - np.median(noise[max(0, k - 3):k + 4]):.3g} from its neighbours) is a "
                    f"spike ({glitches.size} sample(s) far from both neighbours {where}): spikes enter "
                    "Table 1's variance and every model fitted to the log; set despike_sigma in the "
                    f"manifest (e.g. {qy.SPIKE_SIGMA:g}) to replace them")
    if unit in GYRO_UNITS and (msg := noise_level_warning(source, checked, fs_hz, unit)):
        warn.append(msg)  # the range of MEMS gyros' noise says nothing of an accelerometer's
    despiked = despike(noise, despike_sigma, keep_out=keep_out) if despike_sigma else None
    seen = despiked[0] if despiked else checked
    # bursts are judged against a level: a constant rate's, or a motion log's residual (a
    # motion log without its reference, in ``filter``, has none)
    for bu in bursts(seen) if kind in STATIONARY or noise_dps is not None else []:
        a, b = bu["start"], bu["stop"]
        var, var_out = _var_without(seen, a, b)
        if not material(var, var_out, seen.size):
            continue
        after = f" remains after despiking (despike_sigma {despike_sigma:g})" if despike_sigma else ""
        warn.append(f"{source}: {_where(place, t_s, a)}: a burst of {bu['outliers']} outliers in "
                    f"{b - a} samples (up to {bu['peak_dps']:.3g} deg/s, {bu['peak_dps'] / bu['sd_dps']:.3g} "
                    f"robust sigmas, from the local level){after}: the variance is {var:.4g} (deg/s)^2 "
                    f"with it, {var_out:.4g} without; cut it out with the log's time window or "
                    "check the sensor's mounting")
        seen = set_aside(seen, np.arange(a, b))
    stuck = np.zeros(y.size, bool)
    runs = stuck_runs(y, q["hold_samples"])
    ends = [r for r in runs if r["value"] in (float(np.min(y)), float(np.max(y)))]
    if ends:  # a sensor at its range: every sample there is short of the true rate
        r = ends[0]
        n_at = sum(e["stop"] - e["start"] for e in ends)
        values = ", ".join(sorted({f"{e['value']:.6g}" for e in ends}))
        warn.append(f"{source}: {_where(place, t_s, r['start'])}: saturated: {len(ends)} run(s) of "
                    f"{n_at} samples in all at the log's extreme value(s) {values} deg/s, each longer "
                    f"than chance ({r['limit']:.3g} samples): the rate exceeds the sensor's range there "
                    "and every fit to those samples (bias, scale, variance) is wrong; leave them out "
                    "(time window) or log within the range")
    for r in runs:
        a, b = r["start"], r["stop"]
        stuck[a:b] = True
        if r in ends:
            continue
        var, var_out = _var_without(noise, a, b)
        warn.append(f"{source}: {_where(place, t_s, a)}: stuck: one value {r['value']:.6g} deg/s for "
                    f"{b - a} samples ({(b - a) / fs_hz:.3g} s; quantisation and sample-and-hold "
                    f"explain {r['limit']:.3g}): the variance is {var:.4g} (deg/s)^2 with the run, "
                    f"{var_out:.4g} without it")
    if kind in STATIONARY:
        base = set_aside(seen, np.flatnonzero(stuck))
        for s in bias_steps(base, exclude=stuck):
            k = s["at"]
            flat = base - s["size_dps"] * (np.arange(base.size) >= k)
            var, flat = float(np.var(base, ddof=1)), float(np.var(flat, ddof=1))
            if material(var, flat, base.size):
                warn.append(f"{source}: {_where(place, t_s, k)}: a bias step of {s['size_dps']:+.4g} deg/s "
                            f"({abs(s['size_dps']) / white_noise_sd(base):.3g} white-noise sigmas): the "
                            f"variance is {var:.4g} (deg/s)^2 with it, {flat:.4g} without; the slow noise "
                            "terms (K, B) read it as a random walk: cut the log at the step (time window)")
        if ch := noise_change(base, exclude=stuck):
            k = ch["at"]
            warn.append(f"{source}: {_where(place, t_s, k)}: the white noise changes from "
                        f"{ch['sd_before_dps']:.4g} to {ch['sd_after_dps']:.4g} deg/s per sample (a noise "
                        "level change: another sample rate, filter or sensor part-way?): the variance "
                        f"is {np.var(base[:k], ddof=1):.4g} (deg/s)^2 before, {np.var(base[k:], ddof=1):.4g} "
                        "after; cut the log there (time window)")
        if kind == "constant" and (dr := drift(base, fs_hz)):
            warn.append(f"{source}: a drift of {dr['slope_dps_per_s']:.3g} deg/s per s "
                        f"({dr['total_dps']:+.3g} deg/s over the log's {y.size / fs_hz:.4g} s): the "
                        f"variance is {dr['var_dps2']:.4g} (deg/s)^2 with it, {dr['var_detrended_dps2']:.4g} "
                        "without; record after the sensor's warm-up, or cut the log (time window)")
    if unit not in GYRO_UNITS:  # an accelerometer axis: the same detectors, in its unit
        warn = [w.replace("deg/s", SENSOR_UNIT_LABEL[unit]) for w in warn]
    return {"warnings": warn, "spikes": glitches, "quality": q, "despiked": despiked}


def accel_unit(source, means: dict[str, float], declared: str, columns: dict[str, str]) -> str:
    """The accelerometer's unit, 'ms2' or 'g', from the static log's gravity: the magnitude
    norm of the three axes' means (``means``, {axis: mean in the file's unit}) is g whatever
    the orientation, 9.80665 in m/s^2 and 1 in g; the nearer of the two on a log scale decides
    when it is nearer than their geometric midpoint. A magnitude off both by more (a
    gravity-compensated log) or fewer than three axes (their magnitude only bounds g from
    below) decide nothing: the declared unit holds ('auto': m/s^2, REP 145's). ``declared``
    'ms2', 'g' or 'auto'; a declared unit the magnitude contradicts is a DataError naming the
    file and the columns (``columns``: {axis: column name})."""
    mag = float(np.sqrt(sum(m**2 for m in means.values())))
    dist = {u: abs(math.log(mag / g)) if mag > 0 else math.inf for u, g in GRAVITY.items()}
    found = min(dist, key=dist.get)
    if len(means) < 3 or dist[found] >= math.log(STANDARD_GRAVITY_MS2) / 2:
        return "ms2" if declared == "auto" else declared
    if declared not in ("auto", found):
        cols = ", ".join(map(str, columns.values()))
        raise DataError(f"{source}: accelerometer column(s) {cols} declared {SENSOR_UNIT_LABEL[declared]} "
                        f"but the static magnitude of gravity is {mag:.4g}, which is 1 g in "
                        f"{SENSOR_UNIT_LABEL[found]}: check the accelerometer unit")
    return found


def accel_ms2(source, log: dict, reader: dict, accel_axes: list[str]) -> dict[str, np.ndarray]:
    """The accelerometer axes of a :func:`gyroakf.io.readers.read_log` result (``accel_<a>``,
    the file's unit ``accel_unit``) in m/s^2, the unit checked against gravity by
    :func:`accel_unit` (a declared unit the data contradict is a DataError naming the columns:
    ``reader['accel_column']``, EuRoC's ``a_RS_S_<a>``, a bag's ``linear_acceleration.<a>``)."""
    fmt = reader.get("format", "delimited")
    cols = reader.get("accel_column") or [f"a_RS_S_{ax}" if fmt == "euroc" else f"linear_acceleration.{ax}"
                                          for ax in accel_axes]
    raw = {ax: np.asarray(log[f"accel_{ax}"], float) for ax in accel_axes}
    unit = accel_unit(source, {ax: float(np.mean(v)) for ax, v in raw.items()}, log["accel_unit"],
                      dict(zip(accel_axes, cols)))
    scale = GRAVITY["ms2"] / GRAVITY[unit]
    return {ax: v * scale for ax, v in raw.items()}
