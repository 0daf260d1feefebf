"""A synthetic motion rig with known truth (the tests' own generator, not the package's
simulator): sinusoids and a ramp, an encoder logged in rpm turning opposite to the gyro, a
gyro that lags the encoder by tens of ms, a scale error and rate-dependent white noise."""
import numpy as np

from gyroakf.common.units import RPS_PER_DPS

FS = 100.0
DELAY_S = 0.0237  # the gyro lags the encoder
SCALE, BIAS = 1.021, -0.35
C0, C2 = 0.02, 0.12  # true V(w) = C0 + C2 (w in rad/s)^2, (deg/s)^2


def true_var_dps2(w_dps):
    return C0 + C2 * (np.asarray(w_dps, dtype=float) * RPS_PER_DPS) ** 2


def profiles(duration_s=60.0):
    """Rate profiles w(t) in deg/s, as functions of time: two sinusoid mixes and a ramp."""
    def sines(a1, f1, a2, f2):
        return lambda t: a1 * np.sin(2 * np.pi * f1 * t) + a2 * np.sin(2 * np.pi * f2 * t + 0.7)

    def ramp(t):
        # up from -150 to 150 deg/s and back, with smooth (cosine) corners
        u = (t % 20.0) / 20.0
        return -150.0 * np.cos(2 * np.pi * u)

    return [sines(120.0, 0.13, 40.0, 0.41), sines(90.0, 0.21, 60.0, 0.07), ramp]


def motion_log(profile, rng, duration_s=60.0, fs=FS, delay_s=DELAY_S, scale=SCALE, bias=BIAS):
    """(t_s, gyro_dps, encoder_rpm, true rate at the gyro's instant) of one run."""
    t = np.arange(int(duration_s * fs)) / fs
    w_gyro = profile(t - delay_s)  # what the gyro sees: the motion delay_s ago
    gyro = bias + scale * w_gyro + rng.normal(0, 1, t.size) * np.sqrt(true_var_dps2(w_gyro))
    return t, gyro, -profile(t) / 6.0, w_gyro


def write_log(path, t, gyro, enc_rpm):
    """A banner line, then the header and the rows (reader: {skip_rows: 1})."""
    body = "\n".join(f"{a:.3f},{b:.5f},{c:.6f}" for a, b, c in zip(t, gyro, enc_rpm))
    path.write_text("# motion rig v2, logger build 41\nt_s,gyro_dps,enc_rpm\n" + body + "\n")
