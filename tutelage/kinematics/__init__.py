"""The bottom floor: one kinematic tree (Pinocchio), task descriptors, eq. (11)-(12), and
the null-space IK solve, eq. (13), with its limits as objects.

Shared by the robot's mind (its memory and control) and by whatever else needs a body
moved by IK: the world's tutor body and perception's model of the tutor.
"""
