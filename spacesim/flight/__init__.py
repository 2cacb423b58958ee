"""The simulation, GL-free: fixed ticks of held-key input moving a camera, the controls' table of actions,
and flight files (recording and replay).
"""
