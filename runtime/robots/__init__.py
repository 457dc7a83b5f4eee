"""Robots: SDF reading, Pinocchio models and MuJoCo specs for Cassie and the quadrotor."""
