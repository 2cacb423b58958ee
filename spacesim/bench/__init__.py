"""``spacesim bench``: the performance figures and their yardsticks.
"""
