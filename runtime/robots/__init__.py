"""Robots: SDF reading, Pinocchio models and MuJoCo specs for Cassie and the quadrotor.

* :mod:`.sdf`, :mod:`.urdf` read robot descriptions (stdlib XML); :mod:`.assets` finds
  example-robot-data's files;
* :mod:`.tree` turns a description into one kinematic tree with loop closures, from which
  :mod:`.pinocchio_model` builds the Pinocchio model and :mod:`.mujoco_model` the ``MjSpec``;
* :mod:`.cassie` and :mod:`.quadrotor` are the two robots;
* :mod:`.ik` is the damped-least-squares inverse kinematics (loops, limits, CoM and feet);
* :mod:`.scene` builds MuJoCo scenes from plain geometry, :mod:`.pipm_mujoco` simulates the
  prismatic inverted pendulum, :mod:`.render` renders offscreen and writes PNG/GIF/MP4;
* :mod:`.mission_scene` builds a mission's scene (world frame: :func:`.mission_scene.
  cell_center`), :mod:`.playback` plays scene frames in it (IK every frame, collision check
  every frame, optional rendering), :mod:`.walk` turns phase-space plans and paths into scene
  frames, :mod:`.runs` turns runs on the coarse grid (coordination runs) into scene frames and
  :mod:`.videos` writes the short videos of the demo, :mod:`.plots` a top-down picture of a
  played run.

Importing this package chooses MuJoCo's OpenGL back end (:mod:`.gl`) before ``mujoco`` is
imported, unless ``MUJOCO_GL`` is already set.
"""

from stride.runtime.robots import gl as _gl

_gl.configure()
