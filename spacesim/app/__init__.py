"""The commands: the command line, the interactive flight, shot, replay, the session builder every run is
assembled by, and the config file.
"""
