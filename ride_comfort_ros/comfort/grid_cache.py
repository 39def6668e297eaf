"""What is built from a frequency grid alone, kept per grid for the next spectrum on it.

A design study evaluates hundreds of designs on one grid, so the pieces of the sliding-line
Wz and the weightings' |W|² are built once per grid and kept (least recently used out first).
A grid is known by its size and a hash of its values, never by the array's identity.
"""

import collections
from collections.abc import Callable
import hashlib
import threading

import numpy as np


class KeptPerGrid:
    """Up to ``size`` values, each keyed by a grid ``f`` and a hashable ``extra``; thread-safe
    (the Dask workers of a study may run several threads)."""

    def __init__(self, size: int):
        self.size = size
        self._kept: collections.OrderedDict = collections.OrderedDict()
        self._lock = threading.Lock()

    def get(self, f: np.ndarray, extra, make: Callable[[], object]):
        """The value kept for ``(f, extra)``, or ``make()`` kept and returned."""
        key = (f.size, extra, hashlib.blake2b(f.tobytes(), digest_size=16).digest())
        with self._lock:
            found = self._kept.get(key)
            if found is not None:
                self._kept.move_to_end(key)
                return found
        found = make()  # outside the lock: building may take milliseconds
        with self._lock:
            self._kept[key] = found
            while len(self._kept) > self.size:
                self._kept.popitem(last=False)
        return found
