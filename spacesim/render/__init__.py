"""Everything drawn: the starfield, the sky marks, the galaxy, the HUD, and offscreen rendering to images.
"""
