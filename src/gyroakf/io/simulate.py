"""Simulated single-axis MEMS gyro on a rate table (the default ``adis16488-sim`` dataset).

The authors' raw logs are not public, so the pipeline generates the paper's three
turntable experiments from a small, documented sensor model. Only *raw* statistics are
calibrated to the paper (Table 1 variances, the 2-h raw variance, the changing-rate raw
error variance); the filtered numbers are never used, they are what the reproduction tests.

Sensor model (rates in deg/s, sample period dt = 1/fs)::

    y_k = (1 + s) w_k + b0 + n_w,k + n_hf,k + b_bi,k + b_rrw,k + d_k      (then quantised)

=============  ==========================================================================
term           model and source
=============  ==========================================================================
s              scale-factor error; calibrated so the changing-rate raw error variance is
               the paper's 0.2686 (white noise alone gives ~0.03).
b0             constant bias (ADIS16488 datasheet: bias repeatability +-0.2 deg/s).
n_w            white rate noise, var = (ARW/60)^2 fs; ARW 0.26 deg/sqrt(h) (datasheet)
               gives 0.0019 (deg/s)^2 at 100 Hz.
n_hf           the rest of the per-sample variance, v(w) = Table 1 variance at w (linear
               interpolation) minus the white part, with the colour ``excess_colour``:
               ``blue`` (default): ``sqrt(v/2) (e_k - e_{k-1})``, correlated over one
               sample and with no power at DC, so it adds to the per-sample variance
               without changing the ARW. Why this shape: the datasheet's 0.16 deg/s rms
               output noise and its 0.26 deg/sqrt(h) ARW are consistent only if most of
               the per-sample variance sits at high frequency. In an Allan plot it is a
               slope -1 region (like quantisation), still ~10 % of the Allan variance at
               tau = 1 s at 100 Hz.
               ``white``: ``sqrt(v) e_k``, independent samples: the whole per-sample
               variance is then white and the ARW is rate-dependent,
               N(w) = 60 sqrt(V_table(w) / fs) deg/sqrt(h) (:func:`implied_arw_dpsh`;
               about 0.98 at Table 1's 40 deg/s and 100 Hz), the sensor that
               point-sampling a wide-band output without an anti-alias filter gives.
b_bi           bias instability: flicker (1/f) noise with an Allan floor of 0.664 B
               (IEEE 952), B = 5.1 deg/h (datasheet), see :func:`flicker_noise`.
b_rrw          rate random walk K (deg/h/sqrt(h)); not on the datasheet, 0 by default.
d_k            slow thermal drift ``A (1 - exp(-t/T_w))`` on the long log only (the short
               logs are recorded "after the data are smooth and steady", Sec. 2.2); A is
               calibrated so the 2-h raw variance is the paper's 0.0985.
=============  ==========================================================================
"""

from __future__ import annotations

import functools

import numpy as np

from gyroakf.common.units import DPH_PER_DPS, SQRT_S_PER_SQRT_H


def constant_profile(rate_dps: float, duration_s: float, fs_hz: float) -> np.ndarray:
    """True rate of a constant-rate turntable log, deg/s."""
    return np.full(int(round(duration_s * fs_hz)), float(rate_dps))


def changing_profile(start_dps: float, peak_dps: float, ramp_s: float, hold_s: float,
                     static_s: float, fs_hz: float) -> np.ndarray:
    """Sec. 4.3.3 (2): start -> peak at constant acceleration, hold, decelerate to 0, rest.

    The paper gives neither ramp time nor the deceleration; both ramps last ``ramp_s``.
    """
    n_up, n_hold = int(round(ramp_s * fs_hz)), int(round(hold_s * fs_hz))
    n_down, n_rest = int(round(ramp_s * fs_hz)), int(round(static_s * fs_hz))
    up = np.linspace(start_dps, peak_dps, n_up, endpoint=False)
    down = np.linspace(peak_dps, 0.0, n_down, endpoint=False)
    return np.concatenate([up, np.full(n_hold, peak_dps), down, np.zeros(n_rest)])


def white_variance_dps2(arw_dpsh: float, fs_hz: float) -> float:
    """Per-sample variance of white rate noise: sigma^2 = (N / 60)^2 fs, N in deg/sqrt(h)."""
    return (arw_dpsh / SQRT_S_PER_SQRT_H) ** 2 * fs_hz


def implied_arw_dpsh(var_dps2: float, fs_hz: float) -> float:
    """ARW of white noise with per-sample variance sigma^2: N = 60 sqrt(sigma^2 / fs), the
    inverse of :func:`white_variance_dps2`."""
    return SQRT_S_PER_SQRT_H * float(np.sqrt(var_dps2 / fs_hz))


def excess_noise(var_dps2: np.ndarray, colour: str, rng: np.random.Generator) -> np.ndarray:
    """The n_hf term for per-sample variances ``var_dps2`` (one per sample): blue
    sqrt(v/2) (e_k - e_{k-1}) or white sqrt(v) e_k (see the module docstring)."""
    if colour == "blue":
        return np.sqrt(var_dps2 / 2.0) * np.diff(rng.standard_normal(var_dps2.size + 1))
    if colour == "white":
        return np.sqrt(var_dps2) * rng.standard_normal(var_dps2.size)
    raise ValueError(f"excess_colour must be 'blue' or 'white', not {colour!r}")


def flicker_noise(n: int, b_dps: float, rng: np.random.Generator) -> np.ndarray:
    """Flicker (1/f) rate noise whose Allan deviation floor is 0.664 B (IEEE 952).

    Kasdin & Walter (1992): white noise of variance q_d through (1 - z^-1)^(-1/2), whose
    impulse response is h_0 = 1, h_k = h_{k-1} (k - 1/2) / k, has the one-sided PSD
    S(f) ~ (q_d / pi) / f, and flicker noise has AVAR = 2 ln 2 h_{-1}. With q_d = B^2 that is
    AVAR = (2 ln 2 / pi) B^2, i.e. sigma = 0.664 B. Convolution by FFT, so O(n log n).
    """
    if b_dps == 0 or n == 0:
        return np.zeros(n)
    w = rng.standard_normal(n) * b_dps
    size = fft_size(2 * n - 1)  # linear, not circular, convolution
    return np.fft.irfft(np.fft.rfft(w, size) * _flicker_response(n, size), size)[:n]


def fft_size(n: int) -> int:
    """Smallest 2^a 3^b 5^c >= n: a fast FFT length (about 1.4 times cheaper than the next
    power of two on average)."""
    best = 1 << max(0, int(np.ceil(np.log2(max(n, 1)))))
    p5 = 1
    while p5 < best:
        p35 = p5
        while p35 < best:
            p = p35 * (1 << max(0, int(np.ceil(np.log2(n / p35)))))  # times a power of two
            best = min(best, p)
            p35 *= 3
        p5 *= 5
    return best


@functools.lru_cache(maxsize=8)
def _flicker_response(n: int, size: int) -> np.ndarray:
    """rfft of the Kasdin filter's first n taps, once per record length (read-only)."""
    k = np.arange(1, n)
    out = np.fft.rfft(np.r_[1.0, np.cumprod((k - 0.5) / k)], size)
    out.flags.writeable = False
    return out


def table_variance(rate_dps: np.ndarray, table_rate_dps: np.ndarray,
                   table_var_dps2: np.ndarray) -> np.ndarray:
    """Per-sample variance target at each rate: linear interpolation of Table 1."""
    order = np.argsort(table_rate_dps)
    return np.interp(rate_dps, table_rate_dps[order], table_var_dps2[order])


def drift_shape(n: int, fs_hz: float, warmup_s: float) -> np.ndarray:
    """Unit-amplitude thermal warm-up curve 1 - exp(-t/T_w)."""
    t = np.arange(n) / fs_hz
    return 1.0 - np.exp(-t / warmup_s)


def excess_variance(rate_dps: np.ndarray, p: dict) -> np.ndarray:
    """v(w): the Table 1 variance at w less the white part and quantisation, never negative."""
    target = table_variance(rate_dps, np.asarray(p["table_rate_dps"]),
                            np.asarray(p["table_var_dps2"]))
    var_w = white_variance_dps2(p["arw_dpsh"], p["sample_rate_hz"])
    return np.clip(target - var_w - p["quantization_lsb_dps"] ** 2 / 12.0, 0.0, None)


def sensor_arw_dpsh(rate_dps: float, p: dict) -> float:
    """ARW of the simulated sensor at a constant rate: the white part, plus the excess when
    ``excess_colour`` is white (blue noise has no power at DC, so it adds nothing)."""
    var = white_variance_dps2(p["arw_dpsh"], p["sample_rate_hz"])
    if p.get("excess_colour", "blue") == "white":
        var += float(excess_variance(np.array([float(rate_dps)]), p)[0])
    return implied_arw_dpsh(var, p["sample_rate_hz"])


def sensor_noise(rate_dps: np.ndarray, p: dict, rng: np.random.Generator,
                 drift_dps: float = 0.0) -> np.ndarray:
    """Every additive error term of the model above except scale factor and b0, deg/s."""
    n, fs = rate_dps.size, p["sample_rate_hz"]
    var_w = white_variance_dps2(p["arw_dpsh"], fs)
    # Drawn before the white part, so a seed gives the same blue-noise log as before the option.
    noise = excess_noise(excess_variance(rate_dps, p), p.get("excess_colour", "blue"), rng)
    noise += rng.standard_normal(n) * np.sqrt(var_w)
    noise += flicker_noise(n, p["bias_instability_dph"] / DPH_PER_DPS, rng)
    k_dps_per_sqrt_s = p["rrw_dphsh"] / DPH_PER_DPS / SQRT_S_PER_SQRT_H
    if k_dps_per_sqrt_s > 0:
        noise += np.cumsum(rng.standard_normal(n)) * k_dps_per_sqrt_s / np.sqrt(fs)
    if drift_dps:
        noise += drift_dps * drift_shape(n, fs, p["drift_warmup_s"])
    return noise


def gyro_output(rate_dps: np.ndarray, noise_dps: np.ndarray, scale_error: float,
                bias_dps: float, lsb_dps: float) -> np.ndarray:
    """y = (1 + s) w + b0 + noise, rounded to the LSB when one is given."""
    y = (1.0 + scale_error) * rate_dps + bias_dps + noise_dps
    return np.round(y / lsb_dps) * lsb_dps if lsb_dps > 0 else y


def calibrate_scale_error(ref_dps: np.ndarray, target_err_var_dps2: float,
                          noise_var_dps2: float) -> float:
    """s such that var((1+s)w + noise - w) = s^2 var(w) + noise var hits the target."""
    gap = target_err_var_dps2 - noise_var_dps2
    if gap <= 0:
        return 0.0
    return float(np.sqrt(gap / np.var(ref_dps)))


def calibrate_drift(n: int, fs_hz: float, warmup_s: float, target_var_dps2: float,
                    other_var_dps2: float) -> float:
    """Drift amplitude A such that var(A shape) + other expected variance hits the target."""
    gap = target_var_dps2 - other_var_dps2
    if gap <= 0:
        return 0.0
    return float(np.sqrt(gap / np.var(drift_shape(n, fs_hz, warmup_s))))


def expected_slow_variance(p: dict, n: int) -> float:
    """Expected sample variance over n samples of the flicker and RRW terms.

    Flicker: E[sample variance] of the filtered sequence, sum over lags of the filter's
    autocovariance weighted by the triangle (1 - abs(j)/n); RRW: K^2 L / 6 for a record of
    length L.
    """
    b = p["bias_instability_dph"] / DPH_PER_DPS
    fs = p["sample_rate_hz"]
    k = np.arange(1, n)
    h = np.r_[1.0, np.cumprod((k - 0.5) / k)]
    # x_i = sum_j h_j w_{i-j}, so E[x_i^2] = b^2 sum_{j<=i} h_j^2 and the record mean
    # x-bar = (1/n) sum_l w_l C_{n-1-l} with C = cumsum(h): E[x-bar^2] = b^2 sum C^2 / n^2.
    total = b**2 * (np.mean(np.cumsum(h**2)) - np.sum(np.cumsum(h) ** 2) / n**2)
    kk = p["rrw_dphsh"] / DPH_PER_DPS / SQRT_S_PER_SQRT_H
    return float(total * n / (n - 1) + kk**2 * (n / fs) / 6.0)


def simulate_log(rate_dps: np.ndarray, p: dict, scale_error: float, seed_key: int,
                 drift_dps: float = 0.0) -> np.ndarray:
    """Gyro output for one true-rate profile, seeded by (dataset seed, log key)."""
    rng = np.random.default_rng([p["seed"], seed_key])
    noise = sensor_noise(rate_dps, p, rng, drift_dps)
    return gyro_output(rate_dps, noise, scale_error, p["bias_dps"], p["quantization_lsb_dps"])


def calibration(p: dict) -> dict:
    """The two calibrated parameters (scale error, drift amplitude) and the profiles used."""
    fs = p["sample_rate_hz"]
    c = p["changing_rate"]
    ref = changing_profile(c["start_dps"], c["peak_dps"], c["ramp_s"], c["hold_s"],
                           c["static_s"], fs)
    table_r, table_v = np.asarray(p["table_rate_dps"]), np.asarray(p["table_var_dps2"])
    ref_noise = table_variance(ref, table_r, table_v).mean()
    ref_noise += expected_slow_variance(p, ref.size)
    scale_error = calibrate_scale_error(ref, p["target_changing_error_var_dps2"], ref_noise)
    lg = p["long"]
    n_long = int(round(lg["duration_s"] * fs))
    long_other = float(table_variance(np.array([lg["rate_dps"]]), table_r, table_v)[0])
    long_other += expected_slow_variance(p, n_long)
    drift = calibrate_drift(n_long, fs, p["drift_warmup_s"], p["target_long_var_dps2"],
                            long_other)
    return {"scale_error": scale_error, "drift_amplitude_dps": drift,
            "changing_ref_dps": ref, "changing_noise_var_dps2": float(ref_noise),
            "long_expected_other_var_dps2": long_other}
