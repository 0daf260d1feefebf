"""How tables, figures and the report name every filter the pipeline compares."""

FILTER_NAMES = {"kf": "KF", "akf": "A-KF", "akf_mle": "A-KF (MLE q, R)", "sage_husa": "Sage-Husa",
                "iae": "IAE", "vb": "VB-AKF", "rts": "RTS smoother (offline)",
                "lowpass_iir": "IIR low-pass at the A-KF's lag",
                "moving_average": "moving average at the A-KF's lag"}
