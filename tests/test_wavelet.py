"""Haar wavelet variance: closed forms of each process against the exact WV from its
autocovariance and against long simulated records; the measured ADIS16405 log against the
``wv`` R package's published values for the same recording."""
from decimal import Decimal, getcontext
from pathlib import Path

import numpy as np
import pytest
from scipy.signal import lfilter

from gyroakf.noise import wavelet

TAU = np.array([2, 4, 8, 16, 64, 256, 1024])
ADIS = (Path(__file__).resolve().parents[2] / "shared/data/real/adis16405-static"
        / "adis16405_imu1_gyro_dps.csv.gz")

# github.com/SMAC-Group/wv, data/adis_wv.rda (commit 9a558ac2a940d8ad597a234f362c051695d5a843): the
# object adis_wv$wvar[["Gyro. X"]] etc. (modwt, haar, alpha 0.05, not robust; n = 1e6 at 100 Hz),
# read with the rdata package: variance, ci_low, ci_high at scales 2^1 .. 2^18 samples, as
# printed to 11 digits. It is imudata::adis_16405_imu1, our adis16405_imu1_gyro_dps.csv.gz.
REFERENCE = {
    "x": {
        "wv": [5.0917815918e-02, 3.3145333655e-02, 1.8581735814e-02, 9.7350736238e-03, 5.0042951405e-03,
                2.5314459227e-03, 1.3039166056e-03, 6.5226994685e-04, 3.3510009215e-04,
                1.6751392940e-04, 8.7195906059e-05, 5.0193141307e-05, 3.4231657562e-05,
                2.4941848485e-05, 2.9195308580e-05, 3.0170744708e-05, 1.8809172111e-05,
                1.3587840219e-05],
        "lo": [5.0718809654e-02, 3.2962353140e-02, 1.8436913364e-02, 9.6280330812e-03, 4.9267457664e-03,
                2.4762354000e-03, 1.2639710647e-03, 6.2427876452e-04, 3.1503265408e-04,
                1.5358827100e-04, 7.7205003787e-05, 4.2342134353e-05, 2.7014195643e-05,
                1.7967403798e-05, 1.8583385815e-05, 1.6249466540e-05, 8.0766589446e-06,
                4.2496670639e-06],
        "hi": [5.1118001164e-02, 3.3329849115e-02, 1.8728279316e-02, 9.8439175578e-03, 5.0836986884e-03,
                2.5885325620e-03, 1.3457953524e-03, 6.8219621456e-04, 3.5715777463e-04,
                1.8343334317e-04, 9.9270669118e-05, 6.0462416016e-05, 4.4801008215e-05,
                3.6962855389e-05, 5.2446653133e-05, 7.4282028898e-05, 8.2176167364e-05,
                2.1659939896e-04],
    },
    "y": {
        "wv": [5.6751274251e-02, 3.6938930348e-02, 2.0632947712e-02, 1.0762422589e-02, 5.5195277582e-03,
                2.8205491124e-03, 1.4254985093e-03, 7.2562658206e-04, 3.6554880893e-04,
                1.9659622960e-04, 1.1204218871e-04, 6.6636172949e-05, 4.2249550654e-05,
                3.5384151903e-05, 3.5522867302e-05, 4.1941882612e-05, 7.1219225784e-05,
                9.2780932422e-05],
        "lo": [5.6529468605e-02, 3.6735007088e-02, 2.0472138513e-02, 1.0644085985e-02, 5.4339940495e-03,
                2.7590332848e-03, 1.3818283017e-03, 6.9448741022e-04, 3.4365795227e-04,
                1.8025292045e-04, 9.9204400698e-05, 5.6213213884e-05, 3.3341582281e-05,
                2.5489744502e-05, 2.2611000891e-05, 2.2589207682e-05, 3.0581537219e-05,
                2.9017714833e-05],
        "hi": [5.6974393951e-02, 3.7144564234e-02, 2.0795667946e-02, 1.0882752897e-02, 5.6071065429e-03,
                2.8841553179e-03, 1.4712821821e-03, 7.5891846597e-04, 3.8961075265e-04,
                2.1527943247e-04, 1.2755762909e-04, 8.0269612655e-05, 5.5294502246e-05,
                5.2437945433e-05, 6.3813523140e-05, 1.0326321628e-04, 3.1115261124e-04,
                1.4789910592e-03],
    },
    "z": {
        "wv": [7.4071755947e-02, 7.3717136151e-02, 1.8086816061e-02, 1.0896588654e-02, 4.6530456726e-03,
                2.3364716606e-03, 1.1428649023e-03, 5.9666081283e-04, 2.9839516227e-04,
                1.5070592140e-04, 8.1661309510e-05, 4.9167374564e-05, 3.5777911118e-05,
                3.2738533558e-05, 3.7977695472e-05, 4.2807354526e-05, 8.8353089908e-05,
                1.7054403291e-04],
        "lo": [7.3782255245e-02, 7.3310176920e-02, 1.7945850919e-02, 1.0776776847e-02, 4.5809394580e-03,
                2.2855135024e-03, 1.1078531873e-03, 5.7105601273e-04, 2.8052579554e-04,
                1.3817753533e-04, 7.2304561016e-05, 4.1476813871e-05, 2.8234434423e-05,
                2.3583915704e-05, 2.4173547109e-05, 2.3055336611e-05, 3.7938818874e-05,
                5.3338525322e-05],
        "hi": [7.4362971750e-02, 7.4127509191e-02, 1.8229456414e-02, 1.1018419019e-02, 4.7268759174e-03,
                2.3891614351e-03, 1.1795710457e-03, 6.2403572302e-04, 3.1803677353e-04,
                1.6502801348e-04, 9.2969649637e-05, 5.9226782344e-05, 4.6824682299e-05,
                4.8517241305e-05, 6.8223393348e-05, 1.0539405562e-04, 3.8600945648e-04,
                2.7185876805e-03],
    },
}


def test_haar_wv_is_the_mean_square_of_the_modwt_coefficients_without_boundary():
    # the definition, by direct convolution with the Haar filter (no cumulative sums)
    rng = np.random.default_rng(1)
    y = rng.normal(3.0, 1.0, 5000).cumsum() * 0.01 + rng.normal(size=5000)
    r = wavelet.haar_wv(y)
    assert r["level"][-1] == 11 and r["n_coef"][0] == 4999
    for j, tau, wv in zip(r["level"], r["tau"], r["wv"]):
        h = np.r_[np.ones(tau // 2), -np.ones(tau // 2)] / tau
        w = np.convolve(y, h, mode="valid")
        assert w.size == y.size - tau + 1
        assert wv == pytest.approx(np.mean(w**2), rel=1e-10), j


def test_interval_is_chi_square_with_eta3_dof():
    from scipy.stats import chi2

    r = wavelet.haar_wv(np.random.default_rng(0).normal(size=4096), alpha=0.1)
    eta = np.maximum((4096 - r["tau"] + 1) / r["tau"], 1.0)
    np.testing.assert_allclose(r["eta"], eta)
    np.testing.assert_allclose(r["lo"], eta * r["wv"] / chi2.ppf(0.95, eta), rtol=1e-10)
    np.testing.assert_allclose(r["hi"], eta * r["wv"] / chi2.ppf(0.05, eta), rtol=1e-10)


@pytest.mark.parametrize("a", [1e-4, 1e-2, 0.05, 0.3, 2.0])
def test_gm_closed_form_against_its_autocovariance(a):
    acov = 2.5 * np.exp(-a * np.arange(TAU[-1]))
    exact = [wavelet.wv_from_autocovariance(acov, t) for t in TAU]
    np.testing.assert_allclose(wavelet.gm_wv(2.5, a, TAU), exact, rtol=1e-9)


def test_gm_closed_form_keeps_its_digits_for_long_correlation_times():
    # a -> 0: the GM is a random walk of increment variance 2 a sigma2 at scales << 1/a
    a = 1e-9
    np.testing.assert_allclose(wavelet.gm_wv(1.0, a, TAU), wavelet.rw_wv(2 * a, TAU), rtol=1e-6)
    # either side of the series' switch (2 m a = 0.01), against the closed form in 40 digits
    getcontext().prec = 40
    for a, tau in ((1e-3, 8), (1e-3, 10), (1e-3, 12), (1e-6, 4096), (1e-2, 2)):
        phi, m = Decimal(-a).exp(), Decimal(tau // 2)
        bracket = m - 3 * phi - m * phi**2 + 4 * phi ** (m + 1) - phi ** (2 * m + 1)
        exact = bracket / (2 * m**2 * (1 - phi) ** 2)
        assert wavelet.gm_wv(1.0, a, np.array([tau]))[0] == pytest.approx(float(exact), rel=1e-9), (a, tau)


def test_wn_and_qn_closed_forms_against_their_autocovariance():
    wn = np.r_[0.7, np.zeros(TAU[-1] - 1)]
    qn = np.r_[2 * 0.3, -0.3, np.zeros(TAU[-1] - 2)]  # e_t - e_{t-1}, var e = 0.3
    np.testing.assert_allclose(wavelet.wn_wv(0.7, TAU), [wavelet.wv_from_autocovariance(wn, t) for t in TAU])
    np.testing.assert_allclose(wavelet.qn_wv(0.3, TAU), [wavelet.wv_from_autocovariance(qn, t) for t in TAU])


def test_closed_forms_against_long_simulated_records():
    rng = np.random.default_rng(7)
    n, tau = 2_000_000, np.array([2, 4, 8, 16, 32])
    phi = np.exp(-0.05)
    records = {
        "WN": (rng.normal(0, 0.5, n), wavelet.wn_wv(0.25, tau)),
        "QN": (np.diff(rng.normal(0, 0.4, n + 1)), wavelet.qn_wv(0.16, tau)),
        "GM": (lfilter([1.0], [1.0, -phi], rng.normal(0, np.sqrt(1 - phi**2), n)),
               wavelet.gm_wv(1.0, 0.05, tau)),
    }
    for name, (y, model) in records.items():
        r = wavelet.haar_wv(y, levels=5)
        np.testing.assert_allclose(r["wv"], model, rtol=0.03, err_msg=name)
        assert np.all((r["lo"] < model) & (model < r["hi"])), name
    # nonstationary: the WV of one record scatters, the mean over records does not
    walks = [wavelet.haar_wv(np.cumsum(rng.normal(0, 0.1, 20_000)), levels=6)["wv"] for _ in range(200)]
    np.testing.assert_allclose(np.mean(walks, axis=0), wavelet.rw_wv(0.01, 2 ** np.arange(1, 7)), rtol=0.05)
    r = wavelet.haar_wv(1e-3 * np.arange(10_000), levels=6)
    np.testing.assert_allclose(r["wv"], wavelet.dr_wv(1e-3, r["tau"]), rtol=1e-9)


@pytest.mark.skipif(not ADIS.exists(), reason=f"measured log not present at {ADIS}")
def test_adis16405_imu1_matches_the_wv_packages_reference_values():
    import pandas as pd

    log = pd.read_csv(ADIS)
    for axis, ref in REFERENCE.items():
        r = wavelet.haar_wv(log[f"g{axis}_dps"].to_numpy())
        assert r["wv"].size == 18
        for key in ("wv", "lo", "hi"):
            np.testing.assert_allclose(r[key], ref[key], rtol=1e-9, err_msg=f"{axis} {key}")
