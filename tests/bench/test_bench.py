"""``spacesim bench``: the structure of a quick run, the yardstick, the renderer's uniform cache.

No timed assertions here (speed is measured by the benchmark, never by tests): only that the report
has the promised shape and sane, finite, positive figures.
"""
from __future__ import annotations

import dataclasses
import json
import math
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from spacesim.bench import floor, report
from spacesim.bench.galaxy import GALAXY_VIEWS

ROOT = Path(__file__).resolve().parents[2]
#: the tests share one quick run (a module fixture, ~12 s): one xdist worker makes it, not both
pytestmark = pytest.mark.xdist_group("bench-quick-report")


@pytest.fixture(scope="module")
def quick_report() -> dict[str, Any]:
    pytest.importorskip("moderngl")
    # the hang guard: ten times the run's half minute on a cold cache here (with the suite's other worker busy
    # on a loaded two-core machine it took over two minutes)
    proc = subprocess.run([sys.executable, "-m", "spacesim", "bench", "--quick", "--json"], cwd=ROOT,
                          capture_output=True, text=True, timeout=300, check=False)
    if proc.returncode == 3:
        pytest.skip(f"no headless OpenGL (EGL) here: {proc.stderr.strip()}")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.strip().splitlines()
    assert len(lines) == 1, "--json prints exactly one JSON object"
    return dict(json.loads(lines[0]))


def _positive(x: Any) -> bool:
    return isinstance(x, (int, float)) and math.isfinite(x) and x > 0


@pytest.mark.slow
def test_quick_json_has_every_section(quick_report: dict[str, Any]) -> None:
    r = quick_report
    assert r["quick"] is True and r["size"] == [1280, 720]
    assert {"frames", "startup", "camera_step_us", "memory", "verdicts", "targets"} <= r.keys()
    assert [row["n"] for row in r["frames"]] == [1000, 10_000]
    for row in r["frames"]:
        for key in ("python_us", "ticks_us", "render_python_us", "issue_us", "frame_ms", "bare_ms", "psf_ms"):
            s = row[key]
            assert s["n"] == row["frames"] and _positive(s["median"]) and s["p95"] >= s["median"], key
        iso = row["python_isolated_us"]  # the draw-free measurement has frames of its own
        assert iso["n"] >= 100 and _positive(iso["median"]) and iso["p95"] >= iso["median"]
        # the Python part is a part of the time the draws take to submit (issue_us), that part of the frame
        assert row["render_python_us"]["median"] <= row["issue_us"]["median"]
        assert row["vs_psf"] == pytest.approx(row["frame_ms"]["median"] / row["psf_ms"]["median"], rel=1e-2)
    st = r["startup"]
    for key in ("first_frame_cold_s", "first_frame_warm_s", "shot_warm_s", "bare_floor_s"):
        assert _positive(st[key]["median"]), key
    for key in ("quaternion", "matrix_literal", "matrix_reorthonormalised"):
        assert _positive(r["camera_step_us"][key]["median"]), key
    assert _positive(r["memory"]["maxrss_mib"]) and _positive(r["memory"]["tracemalloc_peak_mib"])
    gx = r["galaxy"]
    assert gx["frames"] == 3 and _positive(gx["hipparcos_ms"]) and _positive(gx["hipparcos_all_ms"])
    for name in GALAXY_VIEWS:
        assert _positive(gx[name]["frame_ms"]) and _positive(gx[name]["vs_hipparcos"]), name
    assert _positive(gx["startup"]["shot_s"]) and _positive(gx["startup"]["shot_galaxy_s"])
    pj = r["projections"]
    assert pj["frames"] == 1
    for key in ("equirect", "equirect_faces1024", "six_faces_1024", "perspective", "resample_only"):
        assert pj[f"{key}_ms"]["n"] == 1 and _positive(pj[f"{key}_ms"]["median"]), key
    assert _positive(pj["equirect_vs_six_faces_1024"]) and _positive(pj["equirect_vs_perspective"])
    assert set(r["verdicts"]) == set(report.TARGETS)
    for v in r["verdicts"].values():
        assert isinstance(v["met"], bool) and v["met"] == (v["value"] is not None and v["value"] <= v["target"])


def test_the_solar_system_beside_the_star_only_frame(quick_report: dict[str, Any]) -> None:
    so = quick_report["solar"]
    assert so["size"] == [1280, 720] and so["frames"] == 6
    for key in ("solar_ms", "stars_ms"):
        assert so[key]["n"] == so["frames"] and _positive(so[key]["median"]) and so[key]["p95"] >= so[key]["median"]
    assert so["solar_vs_stars"] == pytest.approx(so["solar_ms"]["median"] / so["stars_ms"]["median"], abs=1e-3)
    assert "Earth" in so["bodies_drawn"]  # the scene has the Solar System in it: the Earth's disc
    # where the difference goes, each pass timed alone: the bodies' pass and both flights' tone maps
    assert set(so["passes_ms"]) == {"bodies", "tone_solar", "tone_stars"}
    assert all(_positive(v) for v in so["passes_ms"].values())
    # the same frames' process CPU beside the wall clock, and the body layer's own main-thread time
    for key in ("solar_cpu_ms", "stars_cpu_ms"):
        assert so[key]["n"] == so["frames"] and _positive(so[key]["median"]), key
    assert so["solar_vs_stars_cpu"] == pytest.approx(so["solar_cpu_ms"]["median"] / so["stars_cpu_ms"]["median"],
                                                     abs=1e-3)
    assert _positive(so["layer_main_ms"]) and so["layer_main_ms"] < so["solar_ms"]["median"]
    assert quick_report["verdicts"]["solar_frame_vs_stars"]["value"] == so["solar_vs_stars"]
    assert "the Solar System" in report.format_table(quick_report)


def test_table_names_every_target(quick_report: dict[str, Any]) -> None:
    table = report.format_table(quick_report)
    for name in report.TARGETS:
        assert name in table
    assert "10000" in table and "bare floor" in table


def test_floor_reads_no_file() -> None:
    """The yardstick is ours: its shaders are written in the module, and it names no path outside it."""
    import inspect

    text = inspect.getsource(floor)
    for name, src in floor.FLOOR_SHADERS.items():
        assert src.startswith("#version 330") and f'{name} = """{src}"""' in text, name
    assert "open(" not in text and "Path(" not in text and "importlib" not in text
    assert floor.FLOOR_SOURCE == "the minimal star pipeline built into spacesim"


def test_floor_stars_are_seeded_unit_points() -> None:
    pts, mag, col = floor.floor_stars(500)
    assert pts.dtype == np.float32 and np.allclose(np.linalg.norm(pts, axis=1), 1.0, atol=1e-6)
    assert mag.min() >= -1.5 and mag.max() <= 9.0 and col.shape == (500, 3)
    again = floor.floor_stars(500)
    assert np.array_equal(pts, again[0]) and np.array_equal(mag, again[1])


def test_uniform_cache_follows_settings_changes(ctx: Any) -> None:
    """render.py writes static uniforms only when settings change: a change must still take effect."""
    from spacesim.gpu.objects import release_framebuffer
    from spacesim.render.starfield import RenderSettings, StarRenderer
    from spacesim.seed.camera import QuaternionCamera
    from spacesim.sky.stars import procedural_field

    field = procedural_field(3, n=3000)
    rbo = ctx.renderbuffer((160, 90), 4)
    fbo = ctx.framebuffer(color_attachments=[rbo])
    cam = QuaternionCamera()

    def frame(r: StarRenderer) -> np.ndarray:
        r.render(cam, fbo)
        return np.frombuffer(fbo.read(components=3), dtype=np.uint8).copy()

    reused = StarRenderer(ctx, (160, 90))
    fresh = StarRenderer(ctx, (160, 90), RenderSettings(exposure=40.0, fov_deg=35.0))
    try:
        reused.set_stars(field)
        fresh.set_stars(field)
        before = frame(reused)
        reused.settings = dataclasses.replace(reused.settings, exposure=40.0, fov_deg=35.0)
        after = frame(reused)
        expected = frame(fresh)
        assert before.sum() > 0 and not np.array_equal(before, after)
        assert np.array_equal(after, expected)
    finally:
        reused.release()
        fresh.release()
        release_framebuffer(ctx, fbo)
        rbo.release()


def test_quick_run_marks_the_1m_ratio_not_measured_never_met(quick_report: dict[str, Any]) -> None:
    """--quick never runs 1M stars, so the 1M/1k ratio is "not measured", not "met"."""
    assert "1M" not in {r["stars"] for r in quick_report["frames"]}
    v = quick_report["verdicts"]["python_cpu_ratio_1m_1k"]
    assert v["value"] is None and v["met"] is False and v["status"] == "not measured"
    line = next(x for x in report.format_table(quick_report).splitlines() if "python_cpu_ratio_1m_1k" in x)
    assert line.rstrip().endswith("not measured") and " met" not in line
    for other in quick_report["verdicts"].values():
        assert other["status"] in ("met", "missed", "not measured")


def test_report_speaks_to_users_not_to_developers(quick_report: dict[str, Any]) -> None:
    """What bench prints names no missing file, no design-document section, no copied yardstick."""
    table = report.format_table(quick_report)
    assert "not found" not in table and "§" not in table and "embedded copy" not in table
    assert table.split("\n")[1].startswith("yardstick: the minimal star pipeline built into spacesim")


def test_readme_says_what_the_recorded_run_measured() -> None:
    """The README's summary of ``spacesim bench`` agrees with the recorded run: the count of targets met
    and each missed one by name and figure (it once said "every target met" beside a MISSED line)."""
    import re

    text = (ROOT / "benchmarks" / "bench-default.txt").read_text(encoding="utf-8")
    block = text.split("\ntargets\n", 1)[1].split("\n\n", 1)[0]
    rows = [line.split() for line in block.splitlines() if line.strip()]
    missed = [r for r in rows if r[-1] == "MISSED"]
    readme = " ".join((ROOT / "README.md").read_text(encoding="utf-8").split())
    assert "every target met" not in readme
    m = re.search(r"last recorded run \(\[benchmarks/bench-default\.txt\].*?\) met (\d+) of its (\d+) targets", readme)
    assert m is not None and (int(m.group(1)), int(m.group(2))) == (len(rows) - len(missed), len(rows))
    names = {"startup_warm_s": "warm startup", "python_cpu_median_us": "Python CPU",
             "shot_vs_bare_floor": "`shot` against the bare floor"}
    for r in missed:
        assert names[r[0]] in readme and f"{float(r[1]):.2f}" in readme, r


def test_driver_timer_counts_the_wrapped_calls_and_no_draw_calls_nothing() -> None:
    from spacesim.bench.instrument import DriverTimer, NoDraw, instrument, restore, stub_draws

    class Obj:
        def __init__(self) -> None:
            self.calls = 0
            self.size = (4, 2)

        def render(self) -> int:
            self.calls += 1
            sum(range(20_000))  # some time inside the "driver"
            return 7

    clock = [0.0, 0.0]
    obj = Obj()
    timed = DriverTimer(obj, clock)
    assert timed.render() == 7 and timed.render() == 7 and obj.calls == 2
    assert clock[0] > 0 and clock[1] >= 0 and timed.size == (4, 2)  # attributes pass through untimed
    assert NoDraw(obj).render() is None and obj.calls == 2

    class Renderer:
        _star_vao: Any = Obj()
        _sprite_tone_vao: Any = None
        _tone_vao: Any = Obj()
        _hdr_fbo: Any = Obj()
        _hdr_tex: Any = Obj()

    r = Renderer()
    originals = {k: getattr(r, k) for k in ("_star_vao", "_sprite_tone_vao", "_tone_vao")}
    saved = instrument(r, clock)
    assert isinstance(r._star_vao, DriverTimer) and r._sprite_tone_vao is None
    restore(r, saved)
    saved = stub_draws(r)
    assert isinstance(r._tone_vao, NoDraw) and r._tone_vao.render() is None
    restore(r, saved)
    assert {k: getattr(r, k) for k in originals} == originals
