"""The relativistic ship: proper acceleration integrates rapidity, |β| < 1 always, ship and galaxy time."""
from __future__ import annotations

import math

import numpy as np

from spacesim.flight.relativistic import MAX_RAPIDITY, Ship
from spacesim.sky import relativity as rel

Z = np.array([0.0, 0.0, 1.0])


def test_constant_proper_acceleration_is_the_hyperbolic_motion() -> None:
    # a = 1 pc/s², c = 1 pc/s for 2 ship seconds: φ = aτ/c, x = (c²/a)(cosh φ − 1), t = (c/a) sinh φ
    s = Ship()
    x = np.zeros(3)
    n = 24_000
    for _ in range(n):
        x += s.step(2.0 / n, thrust=Z, accel=1.0, light_speed=1.0)
    assert math.isclose(s.rapidity, 2.0, rel_tol=1e-12)
    assert math.isclose(s.beta, math.tanh(2.0), rel_tol=1e-12)
    assert math.isclose(s.ship_time, 2.0, rel_tol=1e-12)
    assert math.isclose(s.galaxy_time, math.sinh(2.0), rel_tol=1e-3)
    assert math.isclose(float(x[2]), math.cosh(2.0) - 1.0, rel_tol=1e-3)


def test_holding_thrust_approaches_c_and_never_reaches_it() -> None:
    s = Ship()
    for _ in range(5000):
        s.step(0.01, thrust=Z, accel=10.0, light_speed=1.0)
        assert s.beta < 1.0 and np.float32(np.linalg.norm(s.beta_vector)) < np.float32(1.0)
    assert math.isclose(s.rapidity, MAX_RAPIDITY, rel_tol=1e-9)
    assert s.beta > 0.99999


def test_sideways_thrust_composes_velocities_like_einstein() -> None:
    s = Ship(celerity=np.array([0.0, 0.0, math.sinh(1.0)]))
    b0 = s.beta_vector.copy()
    s.step(1.0, thrust=np.array([1.0, 0.0, 0.0]), accel=0.5, light_speed=1.0)
    # the boost seen in the ship frame is tanh(0.5) along x: the galaxy sees β0 ⊕ v
    v = np.array([math.tanh(0.5), 0.0, 0.0])
    g0 = 1.0 / math.sqrt(1.0 - b0 @ b0)
    expect = (b0 + v / g0 + g0 / (1 + g0) * (b0 @ v) * b0) / (1.0 + b0 @ v)
    assert np.allclose(s.beta_vector, expect, atol=1e-14)
    # γ of the composition is γ0 γ_v (1 + β0·v)
    assert math.isclose(s.gamma, g0 * math.cosh(0.5) * (1.0 + b0 @ v), rel_tol=1e-12)


def test_brake_ends_at_rest_and_the_clocks_differ() -> None:
    s = Ship(celerity=np.array([3.0, 0.0, 4.0]))
    steps = 0
    while s.beta > 0.0 and steps < 10_000:
        s.step(0.01, accel=1.0, light_speed=1.0, brake=True)
        steps += 1
    assert s.beta == 0.0 and steps == math.ceil(math.asinh(5.0) / 0.01)
    assert s.galaxy_time > s.ship_time
    assert math.isclose(float(rel.ship_time(s.galaxy_time, 0.0)), s.galaxy_time)


def test_the_same_inputs_give_the_same_bits() -> None:
    def fly() -> tuple[bytes, float, float]:
        s = Ship()
        for k in range(900):
            t = np.array([math.sin(k / 50.0), 0.3, 1.0])
            s.step(1 / 120, thrust=t, accel=2.0, light_speed=0.5, brake=k % 300 > 250)
        return s.celerity.tobytes(), s.ship_time, s.galaxy_time
    assert fly() == fly()


def test_the_simulation_flies_relativistically_and_brakes() -> None:
    from spacesim.flight.controls import InputState
    from spacesim.flight.simulation import SimSettings, Simulation
    from spacesim.seed.camera import QuaternionCamera

    sim = Simulation(QuaternionCamera(), SimSettings(relativistic=True, light_speed=1.0, speed=1.0), sky=None)
    assert sim.relativistic and sim.beta is None
    keys = InputState()
    keys.press("forward", "W")
    for _ in range(120 * 3):  # 3 ship seconds at a = 1 pc/s², c = 1 pc/s: rapidity 3
        sim.tick(keys)
    b = sim.beta
    assert b is not None and math.isclose(float(np.linalg.norm(b)), math.tanh(3.0), rel_tol=1e-9)
    assert np.allclose(b / np.linalg.norm(b), sim.camera.forward)  # along the thrust
    assert math.isclose(sim.ship.ship_time, 3.0) and math.isclose(sim.ship.galaxy_time, math.sinh(3.0), rel_tol=1e-2)
    assert math.isclose(float(np.linalg.norm(sim.velocity)), math.tanh(3.0), rel_tol=1e-9)  # pc/s = β c
    keys.release("forward", "W")
    keys.press("stop", "X")
    for _ in range(120 * 3 + 2):
        sim.tick(keys)
    assert sim.beta is None and not sim.braking
    # F3 off: back to flight at rest, the view at rest
    keys.press("relativistic", "F3")
    sim.tick(keys)
    sim.tick(keys)
    assert not sim.relativistic and sim.beta is None and sim.message == "relativistic flight off"
