"""Candidates of the GMWM selection whose fit has a vanished process: such a fit is, to the
data, the nested smaller model (the sum without that process), and is ranked as that model,
not as a rival of it.

A process of a fit has vanished when its Haar WV is below ``factor`` (1e-3) times the WV's
standard error s_j at every scale j::

    nu_k,j(theta_hat) < factor s_j   for every j

and the fit without it is as close to the WV, under the fit's own weights W = L L', as the
fit itself, to :data:`OBJECTIVE_TOL`::

    |L' (nu_hat - nu(theta_hat without k))|^2 - Q  <=  0.05      (Q the fit's objective)

With the diagonal weights (L' = diag(1/s)) the first implies the second: every whitened
residual moves by less than ``factor``, so the objective by less than 2 factor sqrt(J Q) +
factor^2 J (J the scales), 0.02 for Q = 5 on 19 scales. A full weighting (the bootstrapped
V) mixes the scales and can move it more, so the objective is tested itself. Criterion
differences' noise (:func:`gyroakf.noise.gmwm.delta_sd`) is of order one, and no record can
tell such a process from none. A search drives a process the data do not
hold to its bound, 40 e-folds under its start (4e-18 of it), far below that line; which of
a vanished fit and the smaller model's own fit then wins the ranking is a numerical accident
(their objectives equal to 1e-15, or the smaller model's search stuck in a worse minimum).
"""

from __future__ import annotations

import numpy as np

from . import gmwm_search

VANISHED = 1e-3  # a process' WV below this many standard errors of the WV at every scale
# ... and the fit without it as close to the WV under the fit's own weights (any weighting,
# the bootstrapped V too): its objective larger by at most this (criterion differences'
# noise is of order one)
OBJECTIVE_TOL = 0.05


def vanished(comps: np.ndarray, se: np.ndarray, factor: float = VANISHED) -> np.ndarray:
    """True for each process (row of ``comps``, its WV at the scales) whose WV is below
    ``factor`` times the WV's standard error ``se`` at every scale.

    Examples
    --------
    >>> import numpy as np
    >>> comps = np.array([[1.0, 0.5], [1e-20, 1e-19]])
    >>> vanished(comps, np.array([0.01, 0.02])).tolist()
    [False, True]
    """
    return np.all(np.asarray(comps) < factor * np.asarray(se), axis=1)


def _restriction(fitted: dict, tau: np.ndarray, nu: np.ndarray, se: np.ndarray, factor: float):
    """(smaller model, its x, its objective) of a fit without its vanished processes; None
    when none has vanished. The objective is the fit's own weighted distance, |L' r|^2."""
    model = fitted["model"]
    comps = gmwm_search.wv_and_jacobian(gmwm_search.kinds_of(model), fitted["x"], tau, 1e-6)[0]
    gone = vanished(comps, se, factor)
    if not gone.any():
        return None
    keep = np.repeat(~gone, [2 if p == "GM" else 1 for p in model])
    r = fitted["white"] @ (nu - comps[~gone].sum(axis=0))
    return tuple(p for p, g in zip(model, gone) if not g), fitted["x"][keep], float(r @ r)


def nested_fits(fits: dict, tau, nu, se, refit, factor: float = VANISHED) -> tuple[dict, dict]:
    """The fits of a selection ({model: fit}, one weighting) with vanished processes
    (:func:`vanished`, ``se`` the WV's standard errors) read as their nested models. A fit
    whose nested model is a candidate too hands that model ``refit(model, x0)`` (its fit
    searched on from x0) from its restriction (the fit without the vanished processes) when
    the restriction's objective is lower than the model's own fit's (the smaller model's
    search stopped in a worse minimum): that model's own optimum near it, never worse than the
    restriction; repeated until no fit improves, each candidate's restriction handed on once
    (a refit that ends above it, its start clipped to the smaller model's bounds or by a
    rounding, would be handed it again without end). Returns (fits, nested): the fits so
    replaced, and {model: nested model} for each candidate that is in effect a smaller
    candidate (its restriction's objective within :data:`OBJECTIVE_TOL` of its own: it is then
    no rival in the ranking). A fit whose nested model is not a candidate (e.g. white noise
    vanished where every candidate has it) is kept as it is."""
    tau, nu, se = (np.asarray(v, float) for v in (tau, nu, se))
    out, handed = dict(fits), set()
    changed = True
    while changed:
        changed = False
        for m in list(out):
            got = _restriction(out[m], tau, nu, se, factor)
            if got and got[0] in out and (m, got[0]) not in handed and got[2] < out[got[0]]["objective"]:
                handed.add((m, got[0]))
                out[got[0]] = refit(got[0], got[1])
                changed = True
    nested = {}
    for m, f in out.items():
        got = _restriction(f, tau, nu, se, factor)
        if got and got[0] in out and got[2] - f["objective"] <= OBJECTIVE_TOL:
            nested[m] = got[0]
    return out, nested
