"""Kinematics of the Panda: where the arm must stand to put its hand or its camera somewhere.

Floor 2 of the package (docs/architecture.md), beside :mod:`twin.assets`: it imports
``twin.core``, ``twin.config``, ``twin.errors`` and ``twin.assets`` only, never the scenes, the
robot, the data generator, perception or training, which all ask it for arm configurations.

* :mod:`~twin.kinematics.model`: the robot alone, without visual meshes (cheap to compile);
* :mod:`~twin.kinematics.ik`: the mink core (frame, posture and limit tasks, the iteration
  loop) and :func:`~twin.kinematics.ik.solve_site_pose`, one site to one target pose;
* :mod:`~twin.kinematics.hand`: :class:`~twin.kinematics.hand.HandIK`, the hand pointing down
  for many nearby targets (warm-started, exact near the target, self-collision check);
* :mod:`~twin.kinematics.views`: the named robot views and the arm pose of each;
* :mod:`~twin.kinematics.camera_rig`: the hand camera moved by a few millimetres from a view
  (the data generator's jitter);
* :mod:`~twin.kinematics.errors`: :class:`~twin.kinematics.errors.UnreachablePoseError`.
"""
