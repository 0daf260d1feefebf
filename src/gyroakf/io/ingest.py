"""Ingest-time cleaning and references of raw logs: despiking, a held log decimated to its
sensor's samples, and the turntable rate of a run known only by its commanded rate and total
angle."""

from __future__ import annotations

import numpy as np

from gyroakf.common.errors import DataError

from .quality import change_indices, hold_grid, robust_sd, set_aside, spike_indices


def despike(y: np.ndarray, k_sigma: float,
            keep_out: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Replace by linear interpolation between their good neighbours the samples more than k
    robust sigmas (:func:`quality.robust_sd`) from the median, and the glitches that
    :func:`quality.spike_indices` finds (which a drifting log's median would hide), except
    where ``keep_out`` is true. Returns (cleaned copy, spike indices)."""
    med = np.median(y)
    sigma = robust_sd(y)
    level = np.flatnonzero(np.abs(y - med) > k_sigma * sigma) if sigma > 0 else np.array([], int)
    bad = np.union1d(level, spike_indices(y, keep_out=keep_out))
    if keep_out is not None:
        bad = bad[~keep_out[bad]]
    return (set_aside(y, bad) if bad.size else y.copy()), bad


def decimate_hold(log: dict, fs_hz: float, source, key: str = "rate_dps") -> tuple[dict, float, list[str]]:
    """A held log at its sensor's rate: with h, phase = :func:`quality.hold_grid` of
    ``log[key]`` (h > 1), every array of the log's length (time, each axis, a reference) taken
    at the first sample of each hold run, not averaged (the held values are the sensor's
    samples)::

        y'_m = y_{phase + m h},   t'_m = t_{phase + m h},   fs' = fs / h

    The ``phase`` samples before the first full run on the grid are a run held from before
    the log and are dropped. Returns (log, fs', messages): the message saying so, and a
    warning for each series whose values also change between the grid's samples (a hold not
    regular enough to decimate exactly: those changes are lost). No hold: (log, fs_hz, []).
    DataError naming ``source`` when an accelerometer series (``accel_*``) is held otherwise
    than ``log[key]``: the two sensors' rates then differ, and decimating would drop its samples.

    Examples
    --------
    >>> import numpy as np
    >>> y = np.repeat(np.arange(50.0) % 7, 3)[1:]  # the log starts inside a run
    >>> out, fs, msgs = decimate_hold({"t_s": np.arange(y.size) / 100.0, "rate_dps": y}, 100.0, "g.csv")
    >>> round(fs, 2), out["rate_dps"][:4].tolist(), round(float(out["t_s"][1] - out["t_s"][0]), 2)
    (33.33, [1.0, 2.0, 3.0, 4.0], 0.03)
    >>> msgs[0]
    "g.csv: held 3 samples; modelled at 33.33 Hz, the sensor's rate (one logged sample in 3, from sample 2)"
    """
    y = np.asarray(log[key])
    h, phase, _ = hold_grid(y)
    if h == 1:
        return log, fs_hz, []
    n = y.size
    for k in sorted(k for k in log if k.startswith("accel_") and np.shape(log[k]) == (n,)):
        if hold_grid(np.asarray(log[k]))[:2] != (h, phase):  # its samples would be dropped
            raise DataError(f"{source}: the gyro is held {h} samples and {k} is not on its grid: the "
                            "two sensors' rates differ; set reader.decimate_hold to false (characterize: "
                            "--keep-hold) to analyse the logged samples")
    out = {k: (v[phase::h] if isinstance(v, np.ndarray) and v.ndim >= 1 and v.shape[0] == n else v)
           for k, v in log.items()}
    msgs = [f"{source}: held {h} samples; modelled at {fs_hz / h:.4g} Hz, the sensor's rate (one logged "
            f"sample in {h}, from sample {phase})"]
    for k in sorted(k for k in log if k.startswith("rate_") and np.shape(log[k]) == (n,)):
        c = change_indices(log[k])
        off = c[(c - phase) % h != 0]
        if off.size:
            msgs.append(f"{source}: {k}: {off.size} of {c.size} value changes fall between the hold's "
                        f"updates (first at sample {int(off[0])}): the hold of {h} is not regular there "
                        "and decimating loses them; set reader.decimate_hold to false to keep every "
                        "logged sample")
    return out, fs_hz / h, msgs


def decimate_sensors(source, fs_hz: float, t_s: np.ndarray, gyro: dict,
                     accel: dict) -> tuple[dict, dict, float, list[str]]:
    """:func:`decimate_hold` of a log read as {axis: gyro samples} and {axis: accelerometer
    samples}, the hold found on the first gyro axis; every axis and the time decimated alike.
    Returns (gyro, accel, rate, messages)."""
    axes = list(gyro)
    log = {"t_s": np.asarray(t_s), "rate_dps": gyro[axes[0]]}
    log |= {f"rate_{ax}_dps": gyro[ax] for ax in axes[1:]} | {f"accel_{ax}_ms2": y for ax, y in accel.items()}
    out, fs, msgs = decimate_hold(log, fs_hz, source)
    if fs == fs_hz:
        return gyro, accel, fs_hz, []
    return ({axes[0]: out["rate_dps"]} | {ax: out[f"rate_{ax}_dps"] for ax in axes[1:]},
            {ax: out[f"accel_{ax}_ms2"] for ax in accel}, fs, msgs)


def modelled_rate_hz(logs: dict) -> float:
    """The one rate (Hz) that ingested logs ({source: log with ``fs_hz``}, as ingest writes
    them) are modelled at, for a stage that combines them; DataError naming each log's rate
    when they differ (a held log decimated beside logs that are not)."""
    rates = {src: float(log["fs_hz"]) for src, log in logs.items()}
    if len(set(rates.values())) > 1:
        raise DataError("logs modelled at different rates cannot be combined: " + ", ".join(
            f"{src} {r:.6g} Hz" for src, r in rates.items()) + " (a held log is decimated to its "
            "sensor's rate; reader.decimate_hold false models every log at the logged rate)")
    return next(iter(rates.values()))


def trapezoid_reference(t_s: np.ndarray, y: np.ndarray, rate_dps: float, angle_deg: float,
                        rest_s: float = 2.0) -> np.ndarray:
    """Turntable rate of a start - constant rate - stop run known only by its commanded rate
    and total angle (no encoder log).

    The rest level is the median of the first and last ``rest_s``; the ramps are located where
    the output, less that level, crosses 10 % and 90 % of the commanded rate, extrapolated
    linearly to 0 and 100 %; the hold then lasts so that the profile turns exactly
    ``angle_deg``. Timing therefore comes from the gyro itself, the levels from the command.
    """
    fs = 1.0 / np.median(np.diff(t_s))
    n_rest = max(1, int(rest_s * fs))
    rest = np.median(np.r_[y[:n_rest], y[-n_rest:]])
    u = (y - rest) / rate_dps  # 0 at rest, 1 at the commanded rate
    above = np.flatnonzero(u > 0.5)
    if above.size == 0:
        raise ValueError("the output never reaches half the commanded rate")
    i_up, i_down = above[0], above[-1]

    def walk(start, step, keep_going):
        i = start
        while 0 < i < u.size - 1 and keep_going(u[i]):
            i += step
        return t_s[i]

    # Rising edge: back from the first sample above 1/2 until below 10 %, forward until 90 %;
    # falling edge the mirror image.
    t10_up = walk(i_up, -1, lambda v: v > 0.1)
    t90_up = walk(i_up, +1, lambda v: v < 0.9)
    t90_dn = walk(i_down, -1, lambda v: v < 0.9)
    t10_dn = walk(i_down, +1, lambda v: v > 0.1)
    ramp_up = (t90_up - t10_up) / 0.8
    ramp_dn = (t10_dn - t90_dn) / 0.8
    t0 = t10_up - 0.1 * ramp_up
    t1 = t0 + ramp_up
    hold = angle_deg / abs(rate_dps) - 0.5 * (ramp_up + ramp_dn)
    t2 = t1 + max(hold, 0.0)
    t3 = t2 + ramp_dn
    return np.interp(t_s, [t0, t1, t2, t3], [0.0, rate_dps, rate_dps, 0.0], left=0.0, right=0.0)
