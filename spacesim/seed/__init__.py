"""The tutorial's mathematics, GL-free: quaternions (§2.2), the matrix and quaternion cameras (§2.1, §2.2.6),
the view matrix (§2.3), the perspective projection, and the drift study of the two cameras.
"""
