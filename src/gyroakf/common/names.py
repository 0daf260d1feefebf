"""How tables, figures and the report name every filter the pipeline compares."""

FILTER_NAMES = {"kf": "KF", "akf": "A-KF", "akf_mle": "A-KF (MLE q, R)", "sage_husa": "Sage-Husa",
                "iae": "IAE", "vb": "VB-AKF", "rts": "RTS smoother (offline)",
                "lowpass_iir": "IIR low-pass at the A-KF's lag",
                "moving_average": "moving average at the A-KF's lag"}


def paper_point_name(filter_name: str, source: str) -> str:
    """A paper point of the trade-off (R = R_static, or the A-KF's R(w) unscaled) as the
    report and its figure name it: with the gmwm state model it is the paper's configuration
    of the filter, not the paper's filter."""
    if source == "gmwm":
        return f"{filter_name} in the paper's configuration (gmwm state model)"
    return f"paper's {filter_name} ({source} model)"
