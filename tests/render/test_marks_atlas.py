"""The label atlas kept in the user cache: the same image and glyphs as drawn afresh, a new key for other
characters or another size."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from spacesim.render import marks

CHARS = "".join(sorted(set("ABCabc012 °−Orion Betelgeuse")))


def test_the_atlas_from_the_cache_is_the_one_drawn(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    drawn = marks._draw_atlas(13, CHARS)
    cold = marks._atlas(13, CHARS)  # drawn and stored
    assert list((tmp_path / "spacesim").glob(f"{marks.ATLAS_CACHE}-13*"))
    monkeypatch.setattr(marks, "_draw_atlas", lambda px, chars: pytest.fail("drawn again, not read from the cache"))
    warm = marks._atlas(13, CHARS)
    for got in (cold, warm):
        img, glyphs, height = got
        assert img.dtype == np.uint8 and np.array_equal(img, drawn[0])
        assert glyphs == drawn[1] and list(glyphs) == list(drawn[1]) and height == drawn[2]
        assert all(type(v) is int for g in glyphs.values() for v in g[:3])
    assert drawn[0][..., 3].max() == 255 and (drawn[0][..., 3] > 0).mean() > 0.01  # glyphs, not an empty image


def test_the_atlas_key_names_size_and_characters() -> None:
    keys = {marks._atlas_key(13, CHARS), marks._atlas_key(14, CHARS), marks._atlas_key(13, CHARS + "Z")}
    assert len(keys) == 3 and marks._atlas_key(13, CHARS) in keys


def test_a_labels_vertices_kept_by_whole_pixel_are_the_ones_laid_out_afresh(ctx: object) -> None:
    """quads keeps a label's glyph corners by its text and whole pixel: asked again (at another fraction of that
    pixel, in another colour) it gives the vertices a fresh atlas lays out, and what it returned before is not
    changed by what the caller or a later call does."""
    import moderngl

    assert isinstance(ctx, moderngl.Context)
    kept, fresh = marks._Glyphs(ctx, 13), marks._Glyphs(ctx, 13)
    try:
        first = kept.quads("Sirius", 100.25, 40.5, (1.0, 0.9, 0.8, 0.5))
        snapshot = first.copy()
        again = kept.quads("Sirius", 100.75, 40.0, (0.2, 0.3, 0.4, 1.0))  # the same whole pixel, another colour
        assert np.array_equal(again, fresh.quads("Sirius", 100.0, 40.0, (0.2, 0.3, 0.4, 1.0)))
        assert np.array_equal(first, snapshot)  # the later call did not recolour the first answer
        again[:, 0] += 5.0  # nor does a caller writing into one answer change the next
        assert np.array_equal(kept.quads("Sirius", 100.0, 40.0, (1.0, 0.9, 0.8, 0.5)), snapshot)
        moved = kept.quads("Sirius", 101.0, 40.0, (1.0, 0.9, 0.8, 0.5))  # the next pixel: laid out there
        assert np.array_equal(moved, fresh.quads("Sirius", 101.0, 40.0, (1.0, 0.9, 0.8, 0.5)))
        assert np.array_equal(moved[:, 0] - 1.0, snapshot[:, 0]) and np.array_equal(moved[:, 1:], snapshot[:, 1:])
    finally:
        kept.release()
        fresh.release()
