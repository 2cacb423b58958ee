"""The sky beyond the stars, GL-free: the NGC/IC and Messier objects of OpenNGC with published distances,
the galaxies of the Local Group, and the 88 constellations as places to look at.
"""
