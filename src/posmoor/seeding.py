"""One seed per scenario, split into independent streams per random source (a leaf module)."""

from __future__ import annotations

import zlib

import numpy as np


def rng_for(seed: int, source: str) -> np.random.Generator:
    """Independent generator for one random source (conventions.md: one seed, split per source).

    The stream is keyed by the source's name (a ``SeedSequence`` spawn key), so adding a new
    noise source never changes the waves of an existing scenario.
    """
    key = zlib.crc32(source.encode())
    return np.random.default_rng(np.random.SeedSequence(entropy=seed, spawn_key=(key,)))
