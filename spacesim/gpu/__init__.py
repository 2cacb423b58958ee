"""The thin GL layer: the EGL context, the GL state of every pass, and the helpers that turn float64 math
into GL bytes and release GL objects safely.
"""
