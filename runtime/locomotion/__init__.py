"""Locomotion: the prismatic inverted pendulum, safety theorems, keyframe decisions."""
