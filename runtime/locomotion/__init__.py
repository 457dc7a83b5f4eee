"""Locomotion: the prismatic inverted pendulum, safety theorems, keyframe decisions (thesis ch. 2, §3.3)."""
