"""Seeds derived from a root seed and an identity string: the same in every process and on every
machine (a digest of the string, never Python's ``hash``)."""

from __future__ import annotations

import hashlib

import numpy as np


def digest_words(text: str, words: int = 4) -> list[int]:
    """32-bit words of the SHA-256 of ``text``: stable entropy for SeedSequence."""
    raw = hashlib.sha256(text.encode("utf-8")).digest()
    return [int.from_bytes(raw[4 * i : 4 * i + 4], "little") for i in range(words)]


def derived_seed(root: int, identity: str) -> int:
    """A 63-bit seed that depends only on the root seed and the identity string."""
    sequence = np.random.SeedSequence(entropy=root, spawn_key=tuple(digest_words(identity)))
    return int(sequence.generate_state(1, np.uint64)[0] >> np.uint64(1))
