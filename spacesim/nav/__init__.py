"""Finding your way, GL-free: resolving names to stars and places, the search prompt's logic, targeting,
and bookmarks.
"""
