"""The window interface of the frame loop and its two backends: GLFW (the only glfw importer) and the
headless EGL window.
"""
