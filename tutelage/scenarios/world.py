"""The simulated world: MuJoCo physics of the robot, the table and the objects.

The robot's model file is loaded as it is and the scene is composed around it with
`mujoco.MjSpec`: a floor, lights, the table, every object as a free body built from its
parts, and for every (hand, graspable object) pair an inactive weld constraint that a
successful grasp switches on.

This is ground truth. The robot's mind never reads it: sensors in `perception` do, and
the success checks do.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from tutelage.description.objects import ObjectDescription
from tutelage.description.robot import HandDescription, RobotDescription
from tutelage.description.tutor import TutorDescription
from tutelage.rendering import RgbdRenderer, mujoco
from tutelage.scenarios.scene import GRAIN_MASS, GRAIN_RADIUS, SceneDescription

_GEOM_TYPES = {
    "box": mujoco.mjtGeom.mjGEOM_BOX,
    "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER,
    "sphere": mujoco.mjtGeom.mjGEOM_SPHERE,
    "capsule": mujoco.mjtGeom.mjGEOM_CAPSULE,
}


@dataclass(frozen=True)
class GraspTolerance:
    """How far the hand's grasp frame may be from an object's grasp pose for the hand to close.

    Attributes:
        radial: |distance of the grasp frame from the object axis - (radius + clearance)| [m].
        height: |height of the grasp frame above the object bottom - grasp height| [m].
        axis_angle: angle [rad] between the grasp axis and the object's axis (either sign).
        normal_angle: angle [rad] between the palm normal and the horizontal direction
            from the grasp frame to the object's axis.
    """

    radial: float = 0.012
    height: float = 0.02
    axis_angle: float = math.radians(20.0)
    normal_angle: float = math.radians(25.0)


@dataclass(frozen=True)
class Pose:
    """A rigid pose in the world frame: rotation (3, 3) and position (3,) [m]."""

    rotation: np.ndarray
    position: np.ndarray

    def matrix(self) -> np.ndarray:
        """The homogeneous transform, shape (4, 4)."""
        t = np.eye(4)
        t[:3, :3], t[:3, 3] = self.rotation, self.position
        return t


@dataclass(frozen=True)
class ServoGroup:
    """The position-servoed joints of one body (robot or tutor) in the MuJoCo model.

    Attributes:
        joint_names: hinge joints in model order, named as in the body's own model file
            (without the prefix the world may have given them).
        qpos, qvel, ctrl: their indices into qpos, qvel and ctrl, shape (n,) each.
    """

    joint_names: list[str]
    qpos: np.ndarray
    qvel: np.ndarray
    ctrl: np.ndarray

    @classmethod
    def of_root(cls, model: mujoco.MjModel, root_body: str, prefix: str = "") -> ServoGroup:
        """The hinge joints of the bodies under `prefix + root_body`, with their actuators."""
        root = model.body(prefix + root_body).id
        names = [
            model.joint(j).name
            for j in range(model.njnt)
            if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE and model.body_rootid[model.jnt_bodyid[j]] == root
        ]
        actuator_of_joint = {model.actuator(i).trnid[0]: i for i in range(model.nu)}
        return cls(
            [name.removeprefix(prefix) for name in names],
            np.array([model.joint(n).qposadr[0] for n in names]),
            np.array([model.joint(n).dofadr[0] for n in names]),
            np.array([actuator_of_joint[model.joint(n).id] for n in names]),
        )


class World:
    """The MuJoCo world of one scenario run.

    Args:
        robot: the robot's description (its model file and named frames).
        scene: the table and the objects with their starting placements.
        tutor: the human tutor standing across the table, or None for none.
        timestep: physics step [s].
        control_period: how long one `step` advances the simulation [s].
        tolerance: when a closing robot hand takes hold of an object.
    """

    def __init__(
        self,
        robot: RobotDescription,
        scene: SceneDescription,
        tutor: TutorDescription | None = None,
        timestep: float = 0.002,
        control_period: float = 0.01,
        tolerance: GraspTolerance = GraspTolerance(),
    ) -> None:
        self.robot = robot
        self.scene = scene
        self.tutor = tutor
        self.tolerance = tolerance
        self.spec = _compose(robot, scene, tutor, timestep)
        self.model = self.spec.compile()
        self.data = mujoco.MjData(self.model)
        self.substeps = max(1, round(control_period / timestep))
        m = self.model
        self.robot_servos = ServoGroup.of_root(m, _root_body(robot.mjcf_path))
        self.joint_names = self.robot_servos.joint_names
        self.tutor_servos = ServoGroup.of_root(m, _root_body(tutor.mjcf_path), tutor.world_prefix) if tutor else None
        self._body = {name: m.body(name).id for name in scene.objects}
        self._grains = [m.body(grain_name(c, i)).id for c, n in scene.contents.items() for i in range(n)]
        self._held: dict[str, str | None] = {side: None for side in robot.hands}
        if tutor is not None:
            self._held.update({_tutor_key(side): None for side in tutor.arms})
        self._renderers: dict[tuple[int, int], RgbdRenderer] = {}
        self.sensors_dark_until = -math.inf
        """[s] until when the object sensors (tracker, camera) report nothing: a blackout (`faults.Blackout`)."""
        self._set_posture(self.robot_servos, robot.rest_vector(self.joint_names))
        if tutor is not None:
            self._set_posture(self.tutor_servos, tutor.rest_vector(self.tutor_servos.joint_names))
        mujoco.mj_forward(m, self.data)

    def _set_posture(self, servos: ServoGroup, q: np.ndarray) -> None:
        self.data.qpos[servos.qpos] = q
        self.data.ctrl[servos.ctrl] = q

    # -- time and stepping ---------------------------------------------------------------

    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return float(self.data.time)

    def step(self, joint_targets: np.ndarray | None = None) -> None:
        """Advance one control period, the robot's position servos tracking `joint_targets`.

        Args:
            joint_targets: target angles [rad], shape (n,), ordered like `joint_names`;
                None keeps the previous targets.
        """
        if joint_targets is not None:
            self.data.ctrl[self.robot_servos.ctrl] = joint_targets
        mujoco.mj_step(self.model, self.data, nstep=self.substeps)

    # -- ground truth, for sensors and success checks ------------------------------------

    @property
    def sensors_dark(self) -> bool:
        """Whether the object sensors are in a blackout now (they take no reading)."""
        return self.time < self.sensors_dark_until

    def joint_positions(self) -> np.ndarray:
        """Robot joint angles [rad], shape (n,), ordered like `joint_names`."""
        return self.data.qpos[self.robot_servos.qpos].copy()

    def joint_velocities(self) -> np.ndarray:
        """Robot joint speeds [rad/s], shape (n,)."""
        return self.data.qvel[self.robot_servos.qvel].copy()

    # -- the tutor's body ----------------------------------------------------------------

    def set_tutor_targets(self, q: np.ndarray) -> None:
        """Targets [rad] of the tutor's joint servos, shape (n,), ordered like `tutor_servos.joint_names`."""
        self.data.ctrl[self._tutor_servos().ctrl] = q

    def tutor_joint_positions(self) -> np.ndarray:
        """The tutor's joint angles [rad], ordered like `tutor_servos.joint_names`."""
        return self.data.qpos[self._tutor_servos().qpos].copy()

    def tutor_grasp(self, side: str, name: str, reach: float = 0.06) -> None:
        """The tutor's hand on `side` takes hold of `name` where it is (a weld at their relative pose).

        Raises:
            ValueError: if the palm is farther than `reach` from the object's surface, or
                the hand already holds something: the gesture did not bring it there.
        """
        tutor = self._tutor()
        arm = tutor.arm(side)
        key = _tutor_key(side)
        if self._held[key] is not None:
            raise ValueError(f"the tutor's {side} hand already holds {self._held[key]!r}")
        obj = self.scene.object(name)
        palm = self.tutor_site_pose(arm.palm).position
        pose = self.object_pose(name)
        local = pose.rotation.T @ (palm - pose.position)
        radial = max(0.0, math.hypot(local[0], local[1]) - obj.proxy.shape.size[0])
        if radial > reach or not -reach < local[2] < obj.height + reach:
            raise ValueError(f"the tutor's {side} palm is {radial:.3f} m from {name!r}: out of reach for a grasp")
        self._switch_weld(key, tutor.world_prefix + arm.hand_body, name, on=True)
        self._held[key] = name

    def tutor_release(self, side: str) -> str | None:
        """The tutor's hand on `side` lets go; returns what it held."""
        key = _tutor_key(side)
        name = self._held[key]
        if name is not None:
            tutor = self._tutor()
            self._switch_weld(key, tutor.world_prefix + tutor.arm(side).hand_body, name, on=False)
            self._held[key] = None
        return name

    def tutor_site_pose(self, site: str) -> Pose:
        """World pose of a site of the tutor, named as in the tutor's model file ("l_palm")."""
        return self.site_pose(self._tutor().world_prefix + site)

    def tutor_held_object(self, side: str) -> str | None:
        return self._held[_tutor_key(side)]

    def _tutor(self) -> TutorDescription:
        if self.tutor is None:
            raise ValueError("this world has no tutor")
        return self.tutor

    def _tutor_servos(self) -> ServoGroup:
        self._tutor()
        return self.tutor_servos

    def object_pose(self, name: str) -> Pose:
        """World pose of an object's frame (bottom centre, z up)."""
        body = self._body_id(name)
        return Pose(self.data.xmat[body].reshape(3, 3).copy(), self.data.xpos[body].copy())

    def object_poses(self, names: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
        """World rotations, shape (n, 3, 3), and positions, shape (n, 3), of objects' frames, in the order of `names`."""
        bodies = [self._body_id(name) for name in names]
        return self.data.xmat[bodies].reshape(-1, 3, 3), self.data.xpos[bodies]

    def object_velocity(self, name: str) -> np.ndarray:
        """Linear and angular velocity of an object in the world frame, shape (6,)."""
        body = self._body_id(name)
        v = np.zeros(6)
        mujoco.mj_objectVelocity(self.model, self.data, mujoco.mjtObj.mjOBJ_BODY, body, v, 0)
        return np.concatenate([v[3:], v[:3]])

    def site_pose(self, site: str) -> Pose:
        """World pose of a site of the robot (e.g. a grasp frame)."""
        s = self.model.site(site).id
        return Pose(self.data.site_xmat[s].reshape(3, 3).copy(), self.data.site_xpos[s].copy())

    def feature_point(self, name: str, feature: str) -> np.ndarray:
        """World position of an object's feature point, shape (3,)."""
        pose = self.object_pose(name)
        return pose.rotation @ self.scene.object(name).feature_point(feature) + pose.position

    def in_contact(self, a: str, b: str) -> bool:
        """Whether any geom of body `a` touches any geom of body `b` (objects or "table")."""
        ids = {self.model.body(a).id, self.model.body(b).id}
        for contact in self.data.contact[: self.data.ncon]:
            bodies = {self.model.geom_bodyid[contact.geom1], self.model.geom_bodyid[contact.geom2]}
            if bodies == ids:
                return True
        return False

    def grain_positions(self) -> np.ndarray:
        """World positions of every grain of the scene, shape (n, 3)."""
        return self.data.xpos[self._grains].reshape(-1, 3).copy()

    def refill(self, container: str) -> int:
        """Put the grains that started in `container` back into it, as a loose column; returns how many.

        Nobody's hand does it: the world places them (between demonstrations, so that each
        pour starts full). The container must stand upright.

        Raises:
            ValueError: for an object that held no grains, or a container that is not upright.
        """
        count = self.scene.contents.get(container, 0)
        if count == 0:
            raise ValueError(f"{container!r} held no grains at the start: there is nothing to refill it with")
        pose = self.object_pose(container)
        if pose.rotation[2, 2] < math.cos(math.radians(10.0)):
            raise ValueError(f"{container!r} is not upright: it cannot be refilled")
        m, d = self.model, self.data
        for i, position in enumerate(grain_column(count, tuple(pose.position))):
            joint = m.body_jntadr[m.body(grain_name(container, i)).id]
            address, velocity = m.jnt_qposadr[joint], m.jnt_dofadr[joint]
            d.qpos[address : address + 7] = [*position, 1.0, 0.0, 0.0, 0.0]
            d.qvel[velocity : velocity + 6] = 0.0
        mujoco.mj_forward(m, d)
        return count

    def clearance(self, name: str, others: Sequence[str] = (), within: float = 0.3) -> float:
        """[m] the smallest distance from object `name` to the robot's body and to the objects `others`.

        Signed (negative when they interpenetrate), measured between the simulator's
        geometries, at most `within`.
        """
        m = self.model
        robot = m.body_rootid[m.geom_bodyid] == m.body(_root_body(self.robot.mjcf_path)).id
        near = np.flatnonzero(robot | np.isin(m.geom_bodyid, [self._body_id(other) for other in others]))
        own = np.flatnonzero(m.geom_bodyid == self._body_id(name))
        return min((float(mujoco.mj_geomDistance(m, self.data, a, b, within, None)) for a in own for b in near),
                   default=within)

    def set_down(self, name: str, at: tuple[float, float]) -> None:
        """Put object `name` upright on the table top at `at` (x, y) [m], at rest (nobody's hand does)."""
        m, d = self.model, self.data
        joint = m.body_jntadr[self._body_id(name)]
        address, velocity = m.jnt_qposadr[joint], m.jnt_dofadr[joint]
        d.qpos[address : address + 7] = [at[0], at[1], self.scene.table.height, 1.0, 0.0, 0.0, 0.0]
        d.qvel[velocity : velocity + 6] = 0.0
        mujoco.mj_forward(m, d)

    def grains_in(self, container: str) -> int:
        """How many grains lie inside `container` (within its wall, between its floor and its top)."""
        pose = self.object_pose(container)
        obj = self.scene.object(container)
        local = (self.grain_positions() - pose.position) @ pose.rotation
        inside = (np.hypot(local[:, 0], local[:, 1]) < obj.proxy.shape.size[0]) & (local[:, 2] > 0.0)
        return int(np.count_nonzero(inside & (local[:, 2] < obj.feature_point("top")[2])))

    def render(self, camera: str, width: int = 320, height: int = 240) -> tuple[np.ndarray, np.ndarray]:
        """Render a camera of the world: colour (height, width, 3) uint8 and depth (height, width) [m].

        Depth is the distance along the camera axis; both come from one render (`RgbdRenderer`).
        """
        renderer = self._renderers.get((width, height))
        if renderer is None:
            renderer = self._renderers[(width, height)] = RgbdRenderer(self.model, width, height)
        return renderer.render(self.data, camera)

    def held_object(self, side: str) -> str | None:
        """The object the robot's hand on `side` holds, or None."""
        return self._held[self._hand(side).side]

    # -- the robot's hands ---------------------------------------------------------------

    def close_hand(self, side: str) -> str | None:
        """Close the hand on `side`; it takes hold of an object only if it is in grasp pose.

        The hand holds the one graspable object whose grasp pose (see `GraspTolerance`)
        its grasp frame is within tolerance of, by switching on the weld constraint
        between them at their current relative pose. Returns that object's name, or None
        if no object is in reach of the closing hand.
        """
        hand = self._hand(side)
        if self._held[side] is not None:
            return self._held[side]
        taken = {held for held in self._held.values() if held is not None}
        candidates = [
            name
            for name, obj in self.scene.objects.items()
            if obj.grasp is not None and name not in taken and self.grasp_error(hand, name) is not None
        ]
        if not candidates:
            return None
        name = min(candidates, key=lambda n: self.grasp_error(hand, n))
        self._switch_weld(side, hand.body, name, on=True)
        self._held[side] = name
        return name

    def open_hand(self, side: str) -> str | None:
        """Open the hand on `side`, letting go of what it holds; returns that object or None."""
        hand = self._hand(side)
        name = self._held[side]
        if name is not None:
            self._switch_weld(side, hand.body, name, on=False)
            self._held[side] = None
        return name

    def slip(self, side: str) -> str | None:
        """What the robot's hand on `side` holds slips out of it (a fault: the hand stays as it is); returns it."""
        return self.open_hand(side)

    def grasp_error(self, hand: HandDescription, name: str) -> float | None:
        """A scalar distance of `hand` from grasping `name`, or None if out of tolerance."""
        obj = self.scene.object(name)
        grasp = self._grasp_frame_in_object(hand, name)
        if obj.grasp is None:
            return None
        rotation, p = grasp
        radial = math.hypot(p[0], p[1])
        radial_error = abs(radial - (obj.grasp.radius + hand.palm_clearance))
        height_error = abs(p[2] - obj.grasp.height)
        axis_angle = math.acos(min(1.0, abs(rotation[2, 1])))
        to_axis = -np.array([p[0], p[1], 0.0]) / max(radial, 1e-9)
        normal_angle = math.acos(float(np.clip(rotation[:, 2] @ to_axis, -1.0, 1.0)))
        tol = self.tolerance
        if (
            radial_error > tol.radial
            or height_error > tol.height
            or axis_angle > tol.axis_angle
            or normal_angle > tol.normal_angle
        ):
            return None
        return radial_error + height_error + 0.05 * (axis_angle + normal_angle)

    def _grasp_frame_in_object(self, hand: HandDescription, name: str) -> tuple[np.ndarray, np.ndarray]:
        """Grasp frame of `hand` in the frame of object `name`: rotation (3, 3), position (3,)."""
        obj = self.object_pose(name)
        site = self.site_pose(hand.grasp_frame)
        return obj.rotation.T @ site.rotation, obj.rotation.T @ (site.position - obj.position)

    def _switch_weld(self, key: str, body: str, name: str, on: bool) -> None:
        eq = self.model.equality(_weld_name(key, name)).id
        if on:
            hand_body = self.model.body(body).id
            obj_body = self._body_id(name)
            r1 = self.data.xmat[hand_body].reshape(3, 3)
            r2 = self.data.xmat[obj_body].reshape(3, 3)
            relpos = r1.T @ (self.data.xpos[obj_body] - self.data.xpos[hand_body])
            relquat = np.zeros(4)
            mujoco.mju_mat2Quat(relquat, (r1.T @ r2).ravel())
            # eq_data of a weld: anchor (3), relative pose of body2 in body1 (3 + 4), torque scale.
            self.model.eq_data[eq, 0:3] = 0.0
            self.model.eq_data[eq, 3:6] = relpos
            self.model.eq_data[eq, 6:10] = relquat
            self.model.eq_data[eq, 10] = 1.0
        self.data.eq_active[eq] = 1 if on else 0

    def _hand(self, side: str) -> HandDescription:
        return self.robot.hand(side)

    def _body_id(self, name: str) -> int:
        try:
            return self._body[name]
        except KeyError:
            raise KeyError(f"world has no object {name!r}; objects are {sorted(self._body)}") from None


def _weld_name(hand: str, name: str) -> str:
    return f"grasp:{hand}:{name}"


def _tutor_key(side: str) -> str:
    return f"tutor_{side}"


def _root_body(mjcf_path) -> str:
    """The name of the one top-level body of a model file."""
    return mujoco.MjSpec.from_file(str(mjcf_path)).worldbody.first_body().name


def _compose(
    robot: RobotDescription, scene: SceneDescription, tutor: TutorDescription | None, timestep: float
) -> mujoco.MjSpec:
    """The robot's model file with floor, lights, table, objects, the tutor and the grasp welds around it."""
    spec = mujoco.MjSpec.from_file(str(robot.mjcf_path))
    spec.option.timestep = timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.impratio = 10.0
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    # Moderate light: bright faces would clip in the camera and lose their hue.
    spec.visual.headlight.ambient = [0.3, 0.3, 0.3]
    spec.visual.headlight.diffuse = [0.3, 0.3, 0.3]
    spec.visual.headlight.specular = [0.0, 0.0, 0.0]
    spec.visual.quality.shadowsize = 0
    spec.visual.quality.offsamples = 0
    world = spec.worldbody
    world.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[3, 3, 0.1], rgba=[0.42, 0.44, 0.47, 1])
    world.add_light(name="key", pos=[0.6, 0.5, 2.6], dir=[0, -0.2, -1], diffuse=[0.45, 0.45, 0.45],
                    specular=[0.1, 0.1, 0.1], castshadow=False)
    world.add_light(name="fill", pos=[1.6, -0.8, 2.2], dir=[-0.5, 0.3, -1], diffuse=[0.2, 0.2, 0.2],
                    specular=[0.0, 0.0, 0.0], castshadow=False)
    table = scene.table
    body = world.add_body(name="table", pos=[table.center[0], table.center[1], table.height / 2.0])
    body.add_geom(
        name="table",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[table.size[0] / 2.0, table.size[1] / 2.0, table.height / 2.0],
        rgba=[0.62, 0.48, 0.34, 1],
        friction=[0.8, 0.01, 0.001],
    )
    for name, obj in scene.objects.items():
        placement = scene.placements[name]
        _add_object(world, obj, (placement.x, placement.y, table.height), placement.yaw)
    for name, count in scene.contents.items():
        placement = scene.placements[name]
        _add_grains(world, name, count, (placement.x, placement.y, table.height))
    hands = {side: hand.body for side, hand in robot.hands.items()}
    if tutor is not None:
        base = tutor.base_pose()
        frame = world.add_frame(pos=base[:3, 3], quat=_quat(base[:3, :3]))
        spec.attach(mujoco.MjSpec.from_file(str(tutor.mjcf_path)), frame=frame, prefix=tutor.world_prefix)
        hands.update({_tutor_key(side): tutor.world_prefix + arm.hand_body for side, arm in tutor.arms.items()})
    for key, body in hands.items():
        for name, obj in scene.objects.items():
            if obj.grasp is not None or key.startswith("tutor"):
                spec.add_equality(
                    name=_weld_name(key, name),
                    type=mujoco.mjtEq.mjEQ_WELD,
                    objtype=mujoco.mjtObj.mjOBJ_BODY,
                    name1=body,
                    name2=name,
                    active=False,
                )
    return spec


def _quat(rotation: np.ndarray) -> np.ndarray:
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(rotation).ravel())
    return quat


def grain_column(count: int, base: tuple[float, float, float]) -> list[list[float]]:
    """World positions of `count` grains in a loose column on the axis of a container whose floor is at `base`."""
    offset = 0.4 * GRAIN_RADIUS
    rings = [(i % 3) * 2.0 * math.pi / 3.0 for i in range(count)]
    return [[base[0] + offset * math.cos(ring), base[1] + offset * math.sin(ring), base[2] + 0.012 + 2.1 * GRAIN_RADIUS * i]
            for i, ring in enumerate(rings)]


def _add_grains(world: mujoco.MjsBody, container: str, count: int, base: tuple[float, float, float]) -> None:
    """`count` grains in a loose column on the axis of `container`, whose floor is at `base`; they settle inside."""
    for i, position in enumerate(grain_column(count, base)):
        body = world.add_body(name=grain_name(container, i), pos=position)
        body.add_freejoint()
        # Stiff contacts (time constant 2 physics steps): with soft ones a falling grain sinks
        # through a container's 4 mm floor. The higher priority makes the grain's own contact
        # parameters govern its contacts with everything else: at equal priority MuJoCo averages
        # the two geoms' solref, which softened them to 12 ms and let grains pass the floor.
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[GRAIN_RADIUS, 0, 0], mass=GRAIN_MASS,
                      rgba=[0.95, 0.75, 0.2, 1.0], friction=[0.3, 0.005, 0.0001], solref=[0.004, 1.0],
                      priority=1)


def grain_name(container: str, index: int) -> str:
    """The simulator's body name of a container's grain."""
    return f"grain.{container}.{index}"


def _add_object(world: mujoco.MjsBody, obj: ObjectDescription, position: tuple[float, float, float], yaw: float) -> None:
    body = world.add_body(name=obj.name, pos=list(position), quat=[math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)])
    body.add_freejoint(name=f"{obj.name}:free")
    for i, (part, mass) in enumerate(zip(obj.parts, obj.part_masses())):
        size = list(part.shape.size) + [0.0] * (3 - len(part.shape.size))
        body.add_geom(
            name=f"{obj.name}:{i}",
            type=_GEOM_TYPES[part.shape.kind],
            size=size,
            pos=list(part.pos),
            quat=list(part.quat),
            mass=mass,
            rgba=list(obj.rgba),
            friction=[0.9, 0.01, 0.001],
            condim=4,
        )
