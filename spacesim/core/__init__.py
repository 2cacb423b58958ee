"""The vocabulary every layer shares: errors and exit codes, the one table of limits, units, file paths
(atomic writes), and the resource finder for shaders and assets. Imports nothing else of spacesim.
"""
