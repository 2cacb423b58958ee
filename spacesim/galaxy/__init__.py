"""The Milky Way as a model, GL-free: its density and light, its dust, and the procedural stars beyond the
catalogue.
"""
