"""The Solar System, GL-free: the clock (UTC, TT and ΔT), the ephemerides of the Sun, the planets and their
major moons (JPL DE421 with a fallback for millennia), the bodies' physical data (IAU WGCCRE 2015) and
their apparent magnitudes (Mallama & Hilton 2018), and what an observer sees of them (light time, phase).

Positions live in the world frame: ICRS axes, parsecs, the origin at the Sun's centre at J2000 (so the
stars stay where they are and the bodies move).
"""
