"""The Spherical Video V1 box: written into real MP4s (moov before and after mdat), read back, and the video
still decodes to the same frames (the chunk offsets were moved with the box)."""
from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pytest

from spacesim.app.spherical import SPHERICAL_UUID, inject_spherical, read_spherical
from spacesim.core.errors import UsageError

ffmpeg = pytest.importorskip("imageio_ffmpeg", reason="imageio-ffmpeg writes the test videos")


def _write(path: Path, faststart: bool, n: int = 6) -> list[np.ndarray]:
    size = (64, 32)
    rng = np.random.default_rng(5)
    frames = [rng.integers(0, 255, (32, 64, 3), dtype=np.uint8) for _ in range(n)]
    params = ["-crf", "0"] + (["-movflags", "+faststart"] if faststart else [])
    w = ffmpeg.write_frames(str(path), size, fps=10, codec="libx264", pix_fmt_in="rgb24", pix_fmt_out="yuv444p",
                            macro_block_size=1, quality=None, ffmpeg_log_level="error", output_params=params)
    w.send(None)
    for f in frames:
        w.send(f)
    w.close()
    return frames


def _decode(path: Path) -> list[bytes]:
    gen = ffmpeg.read_frames(str(path))
    next(gen)  # the metadata
    return [bytes(f) for f in gen]


def _top_level(path: Path) -> list[bytes]:
    data = path.read_bytes()
    out, pos = [], 0
    while pos < len(data):
        size, kind = struct.unpack_from(">I4s", data, pos)
        if size == 1:
            (size,) = struct.unpack_from(">Q", data, pos + 8)
        out.append(kind)
        pos += size
    return out


@pytest.mark.parametrize("faststart", [True, False])
def test_the_box_reads_back_and_the_video_is_unchanged(tmp_path: Path, faststart: bool) -> None:
    mp4 = tmp_path / "v.mp4"
    _write(mp4, faststart)
    order = _top_level(mp4)
    assert (order.index(b"moov") < order.index(b"mdat")) == faststart
    before = _decode(mp4)
    assert read_spherical(mp4) is None
    inject_spherical(mp4, "equirectangular")
    meta = read_spherical(mp4)
    assert meta == {"Spherical": "true", "Stitched": "true", "StitchingSoftware": "spacesim",
                    "ProjectionType": "equirectangular"}
    assert _decode(mp4) == before            # every chunk offset still points at its chunk
    assert _top_level(mp4) == order
    # the box sits in the video track: moov/trak/.../uuid with the V1 UUID, exactly once
    data = mp4.read_bytes()
    assert data.count(SPHERICAL_UUID) == 1
    # injecting again replaces it (stereo now), still once, still the same frames
    inject_spherical(mp4, "equirectangular", "top-bottom")
    assert read_spherical(mp4) == {**meta, "StereoMode": "top-bottom"}
    assert mp4.read_bytes().count(SPHERICAL_UUID) == 1
    assert _decode(mp4) == before


def test_not_an_mp4(tmp_path: Path) -> None:
    bad = tmp_path / "x.mp4"
    bad.write_bytes(b"not a video at all")
    with pytest.raises(UsageError):
        inject_spherical(bad)
    assert bad.read_bytes() == b"not a video at all"   # left as it was
