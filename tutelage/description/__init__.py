"""Descriptions shared by the world and the robot's mind: the robot model file and the object catalogue."""
