"""gyroakf: the dynamic-variance adaptive Kalman filter for MEMS gyros (Zhang et al. 2018).

Modules, in the order of the paper: :mod:`simulate` (the default dataset),
:mod:`variance` (Table 1, Eq. 1), :mod:`timeseries` (Eq. 2-4, 9-10), :mod:`kalman`
(Eq. 5-8), :mod:`metrics` (Table 2 and the experiments); baselines in :mod:`sage_husa`,
:mod:`iae`, :mod:`vb`, :mod:`rts`, :mod:`lowpass` and :mod:`mle`; the paper's numbers in
:mod:`paper`. File I/O: :mod:`io` (results), :mod:`readers` (logs), :mod:`manifest`.
"""

__version__ = "0.1.0"
