"""Generate ``docs/video/relativity-flight.jsonl``: a relativistic flight from the Sun toward Orion, flown
through the simulation's ordinary inputs and recorded (so it replays bit for bit).

Storyline (12 s at 120 Hz, c = 2 pc/s, proper acceleration 1 pc/s²): 1 s at rest looking at Orion; F3;
W held for 8 s (rapidity a·τ/c = 4: β = 0.9993, γ ≈ 27); then X, braking for the last 3 s (rapidity
2.5, β = 0.986). The ship's clock shows 11 s, the galaxy's 96 s, and the ship is 188 pc out.

    .venv/bin/python scripts/make_relativity_flight.py [OUT]
    spacesim replay docs/video/relativity-flight.jsonl --galaxy --out relativity-flight.mp4 --size 480x270
"""
from __future__ import annotations

import sys
from pathlib import Path

from spacesim.flight.controls import InputState
from spacesim.flight.recording import FlightRecorder, make_header, parse_flight, start_camera
from spacesim.flight.simulation import SimSettings, Simulation
from spacesim.seed.camera import look_orientation

TICK_RATE = 120
SETTINGS = SimSettings(speed=1.0, acceleration=1.0, light_speed=2.0)
ORION = (83.8, -1.2)


def main() -> int:
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("docs/video/relativity-flight.jsonl")
    header = make_header((0.0, 0.0, 0.0), look_orientation(*ORION), tick_rate=TICK_RATE, settings=SETTINGS,
                         stars={"source": "hipparcos", "seed": 1}, view={"fov": 90.0},
                         program="scripts/make_relativity_flight.py")
    import json

    parsed = parse_flight((json.dumps(header) + "\n").encode()).header
    sim = Simulation(start_camera(parsed), SETTINGS, tick_rate=TICK_RATE, sky=None, fov_deg=90.0)
    rec = FlightRecorder(out, header)
    rec.attach(sim)
    keys = InputState()
    script = {
        1 * TICK_RATE: lambda: keys.press("relativistic", "F3"),
        1 * TICK_RATE + 2: lambda: keys.press("forward", "W"),
        9 * TICK_RATE: lambda: (keys.release("forward", "W"), keys.press("stop", "X")),
    }
    for tick in range(12 * TICK_RATE):
        act = script.get(tick)
        if act is not None:
            act()
        sim.tick(keys)
    rec.close()
    print(f"{out}: beta {sim.ship.beta:.4f}, ship {sim.ship.ship_time:.2f} s, galaxy {sim.ship.galaxy_time:.2f} s, "
          f"at {sim.camera.position.round(2).tolist()} pc")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
