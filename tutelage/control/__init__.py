"""Task descriptors, null-space inverse kinematics, attractor dynamics, collision avoidance."""
