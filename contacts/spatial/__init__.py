"""The rectangular peg in 3-D: enumeration, kinematics, contact frames and
velocities, statics, and the thesis's four cases (thesis Chapter 3).
"""
