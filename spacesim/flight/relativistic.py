"""Relativistic flight, GL-free: a ship whose thrust is a proper acceleration, so it approaches c and never
reaches it.

State: the ship's celerity u = γβ (its proper velocity over c, a world vector; unbounded, so nothing
cancels near c), its proper time τ (ship time) and the galaxy time t. One tick lasts ``dtau`` seconds
of *ship* time (what the pilot's clock and the window's frames measure):

* thrust along a unit direction d (world axes) with proper acceleration a (pc/s²) is a boost of rapidity
  δ = a·dτ/c in the ship's instantaneous rest frame: its 4-velocity (cosh δ, sinh δ·d) taken to the galaxy
  frame by the ship's boost, γ′ = γ cosh δ + u·(sinh δ d) and
  u′ = sinh δ d + (γ − 1)(sinh δ d·û) û + u cosh δ (exact; collinear thrust adds rapidities);
* braking (X) is thrust against û of at most the rapidity left, so it ends at rest;
* the rapidity stops at :data:`MAX_RAPIDITY` (γ ≈ 548, β = 1 − 1.7·10⁻⁶): the GPU takes β in float32,
  where the next step toward c would be 1;
* the ship moves u·c·dτ (= β c dt) and the galaxy clock advances γ dτ (dτ = dt/γ).

``light_speed`` (pc/s) is c: the real one (:data:`spacesim.sky.relativity.LIGHT_SPEED_PC_S`, 9.7·10⁻⁹ pc/s,
far below the parsecs per second one flies between stars, so any thrust is at once near c) by default, or
one near the flight speeds so the effects build up as the ship accelerates.

>>> s = Ship()
>>> for _ in range(120):
...     _ = s.step(1 / 120, thrust=np.array([0.0, 0.0, 1.0]), accel=1.0, light_speed=1.0)
>>> round(float(s.rapidity), 12), round(float(s.beta_vector[2]), 6)   # a·τ/c = 1 after one ship second
(1.0, 0.761594)
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["MAX_RAPIDITY", "Ship"]

#: The largest rapidity the ship reaches (γ = cosh 7 ≈ 548): β stays below 1 in float32 on the GPU.
MAX_RAPIDITY = 7.0
_MAX_CELERITY = math.sinh(MAX_RAPIDITY)


@dataclass
class Ship:
    """A relativistic ship: celerity u = γβ (world vector), ship time and galaxy time (s)."""

    celerity: np.ndarray = field(default_factory=lambda: np.zeros(3))
    ship_time: float = 0.0
    galaxy_time: float = 0.0

    @property
    def gamma(self) -> float:
        u = self.celerity
        return math.sqrt(1.0 + float(u @ u))

    @property
    def beta_vector(self) -> np.ndarray:
        """β = u/γ, |β| < 1."""
        return np.asarray(self.celerity / self.gamma)

    @property
    def beta(self) -> float:
        return float(np.linalg.norm(self.celerity)) / self.gamma

    @property
    def rapidity(self) -> float:
        return math.asinh(float(np.linalg.norm(self.celerity)))

    def stop(self) -> None:
        self.celerity = np.zeros(3)

    def step(self, dtau: float, thrust: np.ndarray | None = None, accel: float = 0.0, light_speed: float = 1.0,
             brake: bool = False) -> np.ndarray:
        """Advance one tick of ``dtau`` ship seconds; returns the displacement (pc, world frame).

        ``thrust``: a world vector (its length, at most 1, scales the proper acceleration ``accel``, pc/s²);
        ``brake``: thrust against the motion instead, down to rest.
        """
        c = float(light_speed)
        u = np.asarray(self.celerity, dtype=np.float64)
        delta = float(accel) * float(dtau) / c
        speed_u = float(np.linalg.norm(u))
        d: np.ndarray | None = None
        if brake and speed_u > 0.0:
            phi = math.asinh(speed_u)
            if delta >= phi:
                u = np.zeros(3)
            else:
                d = -u / speed_u
        elif thrust is not None:
            t = np.asarray(thrust, dtype=np.float64)
            n = float(np.linalg.norm(t))
            if n > 0.0 and delta > 0.0:
                d, delta = t / n, delta * min(n, 1.0)
        if d is not None:
            g = math.sqrt(1.0 + speed_u * speed_u)
            w = math.sinh(delta) * d
            if speed_u > 0.0:
                uh = u / speed_u
                u = w + (g - 1.0) * float(w @ uh) * uh + u * math.cosh(delta)
            else:
                u = w
            m = float(np.linalg.norm(u))
            if m > _MAX_CELERITY:
                u = u * (_MAX_CELERITY / m)
        self.celerity = u
        gamma = math.sqrt(1.0 + float(u @ u))
        self.ship_time += float(dtau)
        self.galaxy_time += gamma * float(dtau)
        return np.asarray(u * (c * float(dtau)))
