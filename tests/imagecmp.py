"""Image comparison for golden tests: RMS plus an outlier-pixel count, a side-by-side on failure.

On a mismatch, ``tests/golden/NAME-failure.png`` shows actual | expected | diff (the difference
amplified ×4 so faint changes are visible); that file is gitignored.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image


@dataclass(frozen=True)
class Comparison:
    rms: float  # root mean square difference over all channels, in 8-bit units
    outliers: int  # pixels whose largest channel difference exceeds the outlier threshold
    max_diff: int

    def __str__(self) -> str:
        return f"rms {self.rms:.3f}, {self.outliers} outlier pixels, max difference {self.max_diff}"


def load_png(path: Path) -> np.ndarray:
    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"), dtype=np.uint8)


def compare(actual: np.ndarray, expected: np.ndarray, outlier_threshold: int = 24) -> Comparison:
    if actual.shape != expected.shape:
        raise AssertionError(f"image shape {actual.shape} differs from the reference {expected.shape}")
    d = np.abs(actual.astype(np.int16) - expected.astype(np.int16))
    per_pixel = d.max(axis=2)
    return Comparison(
        rms=float(np.sqrt(np.mean(d.astype(np.float64) ** 2))),
        outliers=int(np.count_nonzero(per_pixel > outlier_threshold)),
        max_diff=int(d.max()),
    )


def side_by_side(actual: np.ndarray, expected: np.ndarray) -> np.ndarray:
    d = np.abs(actual.astype(np.int16) - expected.astype(np.int16))
    diff = np.clip(d * 4, 0, 255).astype(np.uint8)
    gap = np.full((actual.shape[0], 4, 3), 128, dtype=np.uint8)
    return np.concatenate([actual, gap, expected, gap, diff], axis=1)


def assert_matches_golden(
    actual: np.ndarray,
    golden_dir: Path,
    name: str,
    regen: bool,
    rms_max: float = 0.75,
    max_outliers: int = 8,
    outlier_threshold: int = 24,
) -> Comparison | None:
    """Compare with ``golden_dir/NAME.png`` (rewrite it when ``regen``); raise with a failure image."""
    golden = golden_dir / f"{name}.png"
    failure = golden_dir / f"{name}-failure.png"
    if regen:
        Image.fromarray(actual).save(golden)
        failure.unlink(missing_ok=True)
        return None
    if not golden.exists():
        raise AssertionError(f"no reference image {golden}: run pytest --regen-golden")
    expected = load_png(golden)
    if actual.shape != expected.shape:
        raise AssertionError(f"{name}: image shape {actual.shape} differs from the reference {expected.shape}")
    c = compare(actual, expected, outlier_threshold)
    if c.rms > rms_max or c.outliers > max_outliers:
        Image.fromarray(side_by_side(actual, expected)).save(failure)
        raise AssertionError(
            f"{name} differs from its reference: {c} (allowed rms {rms_max}, {max_outliers} outliers); "
            f"actual | expected | diff×4 written to {failure}"
        )
    failure.unlink(missing_ok=True)
    return c
