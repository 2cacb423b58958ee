"""The sky as data, GL-free: the Hipparcos-2 catalogue and the procedural field, star colours and photometry,
the eye's adaptation, constellations, the visibility index, and the layout of labels on the sky.
"""
