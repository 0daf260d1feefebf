"""Test helpers shared by several test modules."""
import signal
from contextlib import contextmanager


@contextmanager
def hang_guard(seconds=5):
    """Fail instead of hanging: a guard against endless loops, not a timing assertion."""
    def hang(signum, frame):
        raise AssertionError(f"no answer within {seconds} s (hang)")

    old = signal.signal(signal.SIGALRM, hang)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
