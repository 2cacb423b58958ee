from __future__ import annotations

import math
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from spacesim.app.config import Config, load_config, parse_config
from spacesim.core.errors import UsageError
from spacesim.flight.controls import DEFAULT_BINDINGS


def err(text: str) -> str:
    with pytest.raises(UsageError) as e:
        parse_config(text, "my.toml")
    msg = str(e.value)
    assert "\n" not in msg and msg.startswith("my.toml: ")
    return msg


def test_defaults_without_a_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path))
    cfg = load_config(None)
    assert cfg == Config()
    assert dict(cfg.bindings) == DEFAULT_BINDINGS
    assert cfg.view.fov == 60.0 and cfg.tick_rate == 120 and cfg.path is None


def test_user_config_dir_file_is_read(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path))
    (tmp_path / "spacesim").mkdir()
    (tmp_path / "spacesim" / "config.toml").write_text("[view]\nfov = 75\n")
    cfg = load_config(None)
    assert cfg.view.fov == 75.0 and cfg.path == tmp_path / "spacesim" / "config.toml"


def test_full_config(tmp_path: Path) -> None:
    p = tmp_path / "c.toml"
    p.write_text(
        """
[keys]
forward = ["w", "KP_8"]
pitch_up = "KP_5"
quit = []

[rates]
pitch = 90
yaw = 30.5
roll = 0

[flight]
speed = 0.5
boost = 4
model = "inertial"
damping = 0.0
acceleration = 3
step_mode = true
step_angle = 2.5
tick_rate = 240

[input]
mouse_sensitivity = 0.2
dead_zone = 0.25

[view]
fov = 45.5
width = 800
height = 600
vsync = false

[stars]
source = "procedural"
seed = 7
exposure = 2.0
magnitude_limit = 6.5
""".replace('pitch_up = "KP_5"',
            'pitch_up = "KP_5"'))
    cfg = load_config(str(p))
    assert cfg.bindings["forward"] == ("W", "KP_8")
    assert cfg.bindings["pitch_up"] == ("KP_5",)
    assert cfg.bindings["quit"] == ()
    assert cfg.bindings["help"] == ("H", "F1")
    s = cfg.sim
    assert s.pitch_rate == math.radians(90) and s.yaw_rate == math.radians(30.5) and s.roll_rate == 0.0
    assert (s.speed, s.boost, s.model, s.damping, s.acceleration) == (0.5, 4.0, "inertial", 0.0, 3.0)
    assert s.step_mode is True and s.step_angle == math.radians(2.5)
    assert s.mouse_sensitivity == math.radians(0.2) and s.dead_zone == 0.25
    assert cfg.tick_rate == 240
    assert (cfg.view.fov, cfg.view.width, cfg.view.height, cfg.view.vsync) == (45.5, 800, 600, False)
    assert (cfg.stars.source, cfg.stars.seed, cfg.stars.exposure, cfg.stars.magnitude_limit) == (
        "procedural", 7, 2.0, 6.5)
    assert cfg.path == p
    with pytest.raises(AttributeError):
        cfg.view.fov = 1.0  # type: ignore[misc]  # frozen


def test_rebinding_a_default_key_moves_it() -> None:
    cfg = parse_config('[keys]\nyaw_left = "W"\n', "x.toml")
    assert cfg.bindings["yaw_left"] == ("W",)
    assert cfg.bindings["forward"] == ()  # W left forward
    assert cfg.bindings["yaw_right"] == ("RIGHT",)
    assert cfg.stars.source is None  # "auto"


def test_missing_explicit_file(tmp_path: Path) -> None:
    with pytest.raises(UsageError, match=r"config file .*nope.toml does not exist"):
        load_config(str(tmp_path / "nope.toml"))
    with pytest.raises(UsageError, match="is a directory"):
        load_config(str(tmp_path))
    bad = tmp_path / "latin1.toml"
    bad.write_bytes(b"[view]\n# caf\xe9\n")
    with pytest.raises(UsageError, match=r"latin1.toml: not UTF-8 text \(line 2\)"):
        load_config(str(bad))


def test_syntax_error_names_line() -> None:
    msg = err("[view]\nfov = 60\nwidth = = 3\n")
    assert "TOML syntax error" in msg and "line 3" in msg
    assert "line 3" in err("[view]\nfov = 1\nfov = 2")  # duplicate at the end of the document


def test_unknown_section() -> None:
    msg = err("[flght]\nspeed = 1\n")
    assert "unknown section [flght] (did you mean flight?)" in msg
    assert "valid: [keys], [rates], [flight], [input], [view], [screenshot], [stars]" in msg
    assert "[rates] must be a table" in err("rates = 5")


def test_unknown_key() -> None:
    msg = err("[flight]\nsped = 1\n")
    assert "[flight] sped: unknown key (did you mean speed?)" in msg
    assert "valid: speed, boost, model, damping, acceleration, step_mode, step_angle, tick_rate" in msg


def test_unknown_action_lists_valid() -> None:
    msg = err('[keys]\nfowrard = "W"\n')
    assert "[keys] fowrard: unknown action (did you mean forward?)" in msg
    assert "valid: forward, backward, strafe_left" in msg and "quit" in msg


def test_unknown_key_name_lists_valid() -> None:
    msg = err('[keys]\nforward = "UPP"\n')
    assert "[keys] forward: unknown key name 'UPP' (did you mean UP?)" in msg
    assert "valid: SPACE, APOSTROPHE" in msg and "LEFT_SHIFT" in msg and "KP_ADD" in msg
    assert "key name or an array of key names, got 3" in err("[keys]\nforward = 3\n")
    assert "already bound to forward" in err('[keys]\nforward = "W"\nbackward = "w"\n')


@pytest.mark.parametrize(
    ("text", "expect"),
    [
        ("[flight]\nspeed = true", "[flight] speed: must be a number (pc/s), got true"),
        ('[flight]\nspeed = "fast"', "[flight] speed: must be a number (pc/s), got 'fast'"),
        ("[view]\nvsync = 1", "[view] vsync: must be true or false, got 1"),
        ("[view]\nwidth = 800.0", "[view] width: must be a whole number (pixels), got 800.0"),
        ("[flight]\ntick_rate = true", "[flight] tick_rate: must be a whole number (Hz), got true"),
        ('[flight]\nmodel = "warp"', "[flight] model: must be one of 'direct', 'inertial', got 'warp'"),
        ('[stars]\nsource = "tycho"', "[stars] source: must be one of 'auto', 'hipparcos', 'procedural'"),
        ("[rates]\npitch = [1]", "[rates] pitch: must be a number (degrees per second), got an array"),
    ],
)
def test_wrong_type(text: str, expect: str) -> None:
    assert expect in err(text)


@pytest.mark.parametrize(
    ("text", "expect"),
    [
        ("[rates]\nyaw = -1", "[rates] yaw: must be in [0, 5000] (degrees per second), got -1"),
        ("[view]\nfov = 180", "[view] fov: must be in [0.001, 180) (degrees), got 180"),
        ("[view]\nfov = 0", "[view] fov: must be in [0.001, 180) (degrees), got 0"),
        ("[view]\nfov = 1e-300", "[view] fov: must be in [0.001, 180) (degrees), got 1e-300"),
        ("[view]\nfov = nan", "[view] fov: must be a finite number (degrees), got nan"),
        ("[flight]\nspeed = inf", "[flight] speed: must be a finite number (pc/s), got inf"),
        ("[flight]\nspeed = 1e6", "[flight] speed: must be in [1e-06, 100000] (pc/s), got 1000000.0"),
        ("[flight]\ndamping = -0.5", "[flight] damping: must be in [0, 1000] (1/s), got -0.5"),
        ("[flight]\nstep_angle = 0", "[flight] step_angle: must be in (0, 180] (degrees), got 0"),
        ("[flight]\ntick_rate = 5", "[flight] tick_rate: must be in 10 … 1000 (Hz), got 5"),
        ("[view]\nheight = 0", "[view] height: must be in 1 … 16384 (pixels), got 0"),
        ("[input]\ndead_zone = 1", "[input] dead_zone: must be in [0, 0.99]"),
        ("[stars]\nseed = -1", "[stars] seed: must be in 0 …"),
    ],
)
def test_out_of_range(text: str, expect: str) -> None:
    assert expect in err(text)


def test_config_is_data_only(tmp_path: Path) -> None:
    marker = tmp_path / "pwned"
    err(f'[view]\nfov = "__import__(\'os\').system(\'touch {marker}\')"')
    assert not marker.exists()


_names = st.sampled_from(["keys", "rates", "flight", "input", "view", "stars", "speed", "fov", "forward",
                          "pitch", "model", "width", "seed", "source", "vsync", "W", "x", "tick_rate"])
_values = st.one_of(
    st.integers(-10**6, 10**6).map(str), st.floats().map(repr),
    st.sampled_from(['"W"', '["UP", "kp_add"]', "true", "[]", '"direct"', '"inertial"', "{}", '"auto"',
                     "1e400", "-inf", '"' + "\\u0000" + '"', "[[1]]"]),
    st.text(max_size=8).map(lambda s: '"' + s.replace("\\", "").replace('"', "") + '"'),
)
_lines = st.one_of(
    _names.map(lambda n: f"[{n}]"), st.tuples(_names, _values).map(lambda kv: f"{kv[0]} = {kv[1]}"),
    st.text(max_size=20),
)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(_lines, max_size=8))
def test_fuzz_only_usage_errors(lines: list[str]) -> None:
    try:
        cfg = parse_config("\n".join(lines), "fuzz.toml")
    except UsageError as e:
        assert "\n" not in str(e) and str(e).startswith("fuzz.toml: ")
        return
    assert cfg.sim.problems() == []
    assert 0.0 < cfg.view.fov < 180.0


@settings(max_examples=200, deadline=None)
@given(st.text(max_size=200))
def test_fuzz_any_text(text: str) -> None:
    try:
        parse_config(text, "fuzz.toml")
    except UsageError as e:
        assert "\n" not in str(e)


def test_deep_nesting_is_a_usage_error() -> None:
    err("x = " + "[" * 100_000)


def test_default_config_gives_the_default_render_settings() -> None:
    """`fly` (config) and `shot` (defaults) must draw the same sky unless the user says otherwise."""
    from spacesim.render.starfield import RenderSettings

    assert Config().render_settings() == RenderSettings()
    cfg = parse_config("[stars]\nexposure = 2.0\nmagnitude_limit = 6.0\n[view]\nfov = 40\n", "t.toml")
    rs = cfg.render_settings()
    assert (rs.exposure, rs.limiting_mag, rs.fov_deg) == (2.0 * RenderSettings().exposure, 6.0, 40.0)
    assert cfg.render_settings(fov=25.0).fov_deg == 25.0


def test_view_units() -> None:
    assert Config().view.units == "pc"
    assert parse_config('[view]\nunits = "ly"', "c.toml").view.units == "ly"
    with pytest.raises(UsageError, match=r"\[view\] units: must be one of 'pc', 'ly', got 'au'"):
        parse_config('[view]\nunits = "au"', "c.toml")


def test_screenshot_hud() -> None:
    assert Config().screenshot.hud is True
    assert parse_config("[screenshot]\nhud = false", "c.toml").screenshot.hud is False
    with pytest.raises(UsageError, match=r"\[screenshot\] hud: must be true or false"):
        parse_config('[screenshot]\nhud = "no"', "c.toml")
