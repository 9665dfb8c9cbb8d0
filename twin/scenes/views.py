"""The views a scene renders: the robot views, the hand camera as it stands, and one for people.

The robot views and the arm pose of each are kinematics (:mod:`twin.kinematics.views`): the
scene places its fixed camera of each robot view's name where the hand camera is in that view's
arm configuration. ``hand`` renders the hand camera wherever the arm stands; ``overview`` is a
fixed camera that shows the table, the board and the robot.
"""

from __future__ import annotations

from twin.kinematics.views import ROBOT_VIEWS

#: All views a scene renders: the robot views, the hand camera as it is, and one for people.
VIEWS = ROBOT_VIEWS + ("hand", "overview")
