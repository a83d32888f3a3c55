"""PNG checks of the plotting tests: a file is a valid PNG, big enough, with no temporary
left beside it, and shows something."""

from __future__ import annotations

from pathlib import Path

import numpy as np

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def read_png(path: Path) -> np.ndarray:
    from matplotlib.image import imread

    return imread(str(path))[..., :3]  # floats in [0, 1]


def non_background(img: np.ndarray) -> np.ndarray:
    return np.any(img < 0.97, axis=-1)


def check_png(path: Path, min_bytes: int = 5000) -> np.ndarray:
    assert path.is_file()
    data = path.read_bytes()
    assert data[:8] == PNG_MAGIC
    assert len(data) > min_bytes
    leftovers = [p for p in path.parent.iterdir() if p.name.endswith(".tmp")]
    assert leftovers == []
    return read_png(path)
