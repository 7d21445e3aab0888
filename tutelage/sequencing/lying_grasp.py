"""Taking up an object that lies on its side (it fell over): from above, then lifting it upright.

A hand holds an object with its grasp axis y along the object's axis and its palm
normal z towards that axis. For a standing object the palm faces it from the side; for
a lying one y is horizontal and the palm must face it from above, or the hand would
meet the table. Which way along the axis y runs, and how far the palm turns from
straight down, decide whether the arm can get there at all: a hand reaching for a
bar across its path from above takes it with the fingers continuing the arm, not
pointing back at the body. So the candidates are ranked by how well the fingers x
continue the line from the shoulder to the grasp point, and the robot imagines each
reach in its own kinematic model (the null-space IK with its joint limits, on a copy
of its tree) until one gets there clear of the table and the other objects. Lifting
with the object kept upright (`CarryTo`'s inclination task) then turns it in the hand.
"""

from __future__ import annotations

import math

import numpy as np

from tutelage.control.collision import CollisionAvoidance
from tutelage.kinematics.configuration import Configuration
from tutelage.kinematics.ik import Goal, NullSpaceIK
from tutelage.kinematics.limits import standard_limits
from tutelage.kinematics.tasks import Orientation, Position
from tutelage.kinematics.tree import cross
from tutelage.memory.pom import PersistentObjectMemory

GRASPABLE_TILT = math.radians(20.0)
"""[rad] how far from upright, or from lying on its side, an object's axis may be tilted for a hand to
take it. One leaning in between (on another object) is out of the hands' reach."""

PALM_FROM_DOWN = math.radians(25.0)
"""[rad] how far from straight down the palm of a hand taking a lying object may face. The hand is a
flat plate reaching 8 cm either side of its grasp frame: turned by this much its low end dips
3.4 cm, while the grasp frame sits 5.8 cm above the table over a cylinder of 2.7 cm radius; at 40
degrees the fingertips struck the table and pushed the cylinder away."""

IMAGINED_PERIODS = 200
"""Control periods (2 s at the joint speed limit) each leg of an imagined reach may take."""

STANDOFF = 0.08
"""[m] the pre-grasp a reach comes through: this far behind the grasp target, as `ReachPreGrasp` does."""

REACHED = (0.003, 0.03)
"""([m], [rad]) how near its target the imagined grasp frame must come: the grasp's own tolerances."""

OUT_OF_REACH = 0.005
"""[m] the best imagined reach falling this far short, the hand cannot take the object."""

CLEARANCE = 0.01
"""[m] how far the imagined arm must stay from the table and the other objects (a forearm reaching
across the body low over the table meets it, and the real arm stops there)."""


def tilt_from_upright(pose: np.ndarray) -> float:
    """Angle [rad] between the axis z of an object's world pose (4, 4) and world z."""
    return math.acos(float(np.clip(pose[2, 2], -1.0, 1.0)))


def lies_on_its_side(pose: np.ndarray) -> bool:
    """Whether an object at world pose (4, 4) lies with its axis within `GRASPABLE_TILT` of horizontal."""
    return abs(tilt_from_upright(pose) - math.pi / 2) <= GRASPABLE_TILT


def candidate_axes(up: np.ndarray, turns: int = 5) -> list[tuple[np.ndarray, np.ndarray]]:
    """Grasp axes (y, z), world (3,) each, for an object lying along `up` (3,): y along its axis,
    either way, z facing the axis from above, turned up to `PALM_FROM_DOWN` about it."""
    down = np.array([0.0, 0.0, -1.0])
    across = cross(up, down)
    across /= np.linalg.norm(across)
    below = down - (down @ up) * up
    below /= np.linalg.norm(below)
    return [(y, math.cos(turn) * below + math.sin(turn) * across)
            for y in (up, -up) for turn in np.linspace(-PALM_FROM_DOWN, PALM_FROM_DOWN, turns)]


def lying_grasp_target(pom: PersistentObjectMemory, obj: str, side: str, axis_point: np.ndarray, offset: float,
                       name: str) -> float:
    """Put tree frame `name` (a child of `obj`) where `side`'s grasp frame takes the lying `obj`
    at `axis_point` (3,); returns how far [m] the imagined reach for it falls short (`imagined_miss`).

    The grasp frame sits `offset` [m] from the axis point against its palm normal. The
    candidates of `candidate_axes` are tried best-ranked first (fingers along the line
    from the shoulder to the axis point) in an imagined reach; the first that gets
    there wins, else the one that came nearest.
    """
    shoulder = pom.pose(pom.robot.description.hand(side).shoulder_body)[:3, 3]
    arm = (axis_point - shoulder) / np.linalg.norm(axis_point - shoulder)
    poses = []
    for y, z in candidate_axes(pom.pose(obj)[:3, 2]):
        pose = np.eye(4)
        pose[:3, :3] = np.column_stack([cross(y, z), y, z])
        pose[:3, 3] = axis_point - offset * z
        poses.append(pose)
    poses.sort(key=lambda pose: -float(pose[:3, 0] @ arm))
    collision = CollisionAvoidance(pom, activation=CLEARANCE)
    collision.ignore(f"{side}_hand", obj)
    best, nearest = poses[0], math.inf
    for pose in poses:
        pom.tree.put_at(name, obj, pose)
        miss = imagined_miss(pom, side, name, collision)
        if miss < nearest:
            best, nearest = pose, miss
        if miss <= 0.0:
            break
    pom.tree.put_at(name, obj, best)
    return nearest


def imagined_miss(pom: PersistentObjectMemory, side: str, target: str, collision: CollisionAvoidance) -> float:
    """How far [m] an imagined reach of `side`'s hand falls short of tree frame `target`.

    The robot imagines the reach as `ReachPreGrasp` and `Grasp` make it: to `STANDOFF`
    behind the target along its palm normal, then onto it, each for up to
    `IMAGINED_PERIODS` steps of the null-space IK with the joint limits and the joint
    speed limit, on a copy of the memory's tree from the sensed joint angles. Each leg
    adds how far the grasp frame stays outside `REACHED` (the orientation at a lever of
    0.1 m per radian) and how far the arm comes within `CLEARANCE` of the table or
    another object, as `collision` (activation `CLEARANCE`, the hand's pair with the
    object it takes ignored) measures it; 0 if both legs got there clear.
    """
    robot = pom.robot.description
    configuration = Configuration.mirroring(pom.tree)
    ik = NullSpaceIK(0.01, standard_limits(configuration.tree.robot, robot.max_joint_speed))
    grasp = robot.hand(side).grasp_frame
    position, orientation = Position(grasp, relative_to=target), Orientation(grasp, relative_to=target)
    miss = 0.0
    for behind in (STANDOFF, 0.0):
        goals = [Goal(position, np.array([0.0, 0.0, -behind])), Goal(orientation, np.zeros(3))]
        for _ in range(IMAGINED_PERIODS):
            report = ik.step(configuration, goals)
            off, turned = report.errors[position.key], report.errors[orientation.key]
            if off <= REACHED[0] and turned <= REACHED[1]:
                break
        nearest = min((p.distance for p in collision.proximities(configuration.tree)), default=CLEARANCE)
        miss += max(0.0, off - REACHED[0]) + 0.1 * max(0.0, turned - REACHED[1]) + CLEARANCE - nearest
    return miss
