"""The learned movement primitive: a `LearnedSkill` executed on the linked objects (Sect. 5.1, 5.4).

The skill's positional space, e.g. `L1.bottom@L2.top`, becomes the relative position
task of eq. (11)-(12) between the feature frames of whatever objects are linked as L1
and L2 when the primitive starts (roles, never names). Through the body schema the
same task works one-handed (the frame object stands on the table) and bimanually
(both objects hang from the hands): the IK moves whatever chains carry the two frames.

A skill with an angle model (`L1.angle@L2`, footnote 1: the tilt a camera sees, as of a
bottle over a glass) is tracked in that space too, by a `ViewedAngle` task beside the
position; its object is then not kept upright but only kept tilting in the view's plane.

Tracking is time-indexed: at time t of the movement the target is the GMR mean mu(t),
weighted per axis by the GMR's spread, W_t ~ Sigma_t^-1 (eq. 10, its diagonal): where
the demonstrations agreed the robot follows tightly, where they varied it may deviate.
The robot does not start where the tutor did (it has just lifted the object), so the
start offset x(0) - mu(0) is faded out, axis by axis, as that axis's spread shrinks
towards its final value:

    x*_i(t) = mu_i(t) + s_i(t)^p_i d_i,   d_i = x_i(0) - mu_i(0),
    s_i(t) = (sigma_i(t) - sigma_i(T)) / (sigma_i(0) - sigma_i(T)),   p_i = max(1, |d_i| / (sigma_i(0) - sigma_i(T))),

with s made non-increasing, so the consistent end of the movement is reproduced
exactly. Per axis, because the demonstrations agree on different axes at different
times: in a stacking they agree on the horizontal position once the object is over the
other one, long before they agree on its height, so the horizontal offset must be gone
before the descent. The power p_i > 1 when the robot starts farther out than the
demonstrations varied: a robot starting 2.5 spreads away would otherwise still be 2.5
times the remaining spread off when the demonstrations put the object down. (An axis
whose spread hardly shrinks fades linearly in time; p is at most `MAX_POWER`.) A movement
that returns (a pour puts the bottle back where it stood: the demonstrations agree while
pouring, not at either end) fades to its narrowest spread and the offset back in after
it, so the robot ends where its own bottle stood. The movement's clock runs slower than
the skill's where the target would move faster than the robot's task speed (or turn
faster than `MAX_ANGLE_SPEED`), and at the skill's pace elsewhere.

One guard is not learned. The demonstrations may have slid one object onto the other's
top while still coming down (the GMR mean also cuts the corner between carrying over and
putting down); a new L2 may have a rim above its top, as the candle holder's cup has. So
in a space that puts one object's bottom on the other's top (`L1.bottom@L2.top` or its
mirror), the bottom is kept `RIM_CLEARANCE` above the highest point of the lower object
(from its shape in the POM) while it is more than `ALIGNED` from its final place
horizontally but near enough for the two to touch, measured as it is, every control
period: the robot lands an object only once it is over its place.

With an `optimisation` (Sect. 5.2), this target only starts the optimisation: the
movement becomes K attractor vectors at knot times over the duration, optimised by
R-Prop on a kinematic rollout against imitation (eq. 10), joint limits, collisions and
smoothness (`tutelage.sequencing.movement_planning`), and the controller's attractor
follows the vectors, interpolated, instead.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Mapping

import numpy as np

from tutelage.control.movement_optimisation import OptimisedMovement
from tutelage.control.rollout import interpolation_basis
from tutelage.kinematics.tasks import Inclination, Position, Stacked, Task, Tilt, ViewedAngle
from tutelage.learning.gmr import GaussianSeries
from tutelage.learning.skill import LearnedSkill
from tutelage.learning.task_space_pool import CAMERA_AXIS, TaskSpace
from tutelage.memory.pom import feature_frame
from tutelage.sequencing.primitive import Primitive, RobotContext, Status

UPRIGHT = np.zeros(1)
SPREAD_FLOOR = 0.002
"""[m] an axis whose spread shrinks by less than this over the movement fades linearly in time."""
RETURN_SHARE = 0.5
"""An axis whose spread grows back after its narrowest by more than this share of how much it
had narrowed is a movement that returns: the start offset fades back in after the narrowest."""
MAX_POWER = 4.0
"""The largest power of the fade (a robot starting four or more spreads out)."""
OMEGA = 10.0
"""[1/s] the natural frequency of the task's attractor (it settles in about half a second)."""
ANGLE_TOLERANCE = 0.05
"""[rad] of the final angle."""
MAX_ANGLE_SPEED = 1.0
"""[rad/s] the fastest the angle target may turn; the movement's clock slows where the skill turns faster."""
ALIGNED = 0.01
"""[m] horizontally this close to its final place, an object may come down onto the other's top."""
RIM_CLEARANCE = 0.01
"""[m] how far above the lower object's highest point the upper one's bottom stays until aligned."""
APART = 0.01
"""[m] objects that must not touch are avoided only this close: a pour holds the bottle's
mouth about 2 cm above the glass's rim, as the demonstrations did, and a wider margin
would push it off the glass. A hand holding one of two objects that are put together (stacked) is
avoided this close to the other: its palm is at its object's side, 2-3 cm from the other
when they touch (at the full activation distance a bimanual stack stalled 1 cm short)."""
IN_VIEW_PLANE = np.array([np.pi / 2])
"""The tilting object's up axis stays at right angles to the viewing axis."""
STEADY_ROLE = "L2"
"""Held in both hands, the object linked as this keeps its place and the other comes to it
(Fig. 8b). A role, not the space's frame object: both spaces of a mirror pair must move the
same object, and holding L1 (the one lifted higher) still would send L2's top down past
the table to meet it."""


Optimiser = Callable[["LearnedMovement", RobotContext], OptimisedMovement]
"""Optimises a prepared movement's attractor vectors from the context's state."""


def _radius_about(corners: np.ndarray, point: np.ndarray) -> float:
    """[m] the largest horizontal distance of a proxy's corners (8, 3) from a point (3,), object frame."""
    return float(np.max(np.hypot(*(corners[:, :2] - point[:2]).T)))


class LearnedMovement(Primitive):
    """Track a learned skill's GMR on the objects linked now.

    Args:
        skill: the learned skill (its positional space relates L1 and L2).
        max_speed: [m/s] the fastest the task's target may move; slower skills keep their timing.
        tolerance: [m] of the final relative position. A movement that cannot get
            nearer by its timeout is done if it is within `end_spread`, else it fails.
        min_weight: the smallest per-axis weight (the loosest phase), in (0, 1].
        timeout: [s] after the movement's duration (its clock's) to reach the final position.
        optimisation: if given, optimises the movement's attractor vectors when it starts
            (e.g. a `MovementOptimisation`); without, the planned target is tracked as it is.
        touch: whether the two objects may touch (stacking); if not (pouring), collision
            avoidance, and the optimisation's collision term, keep them apart.
        roles: linked object -> the object bound to it for the movement (a sequence's
            roles, kept while the saliency may link others); None: those linked when it starts.
    """

    def __init__(
        self,
        skill: LearnedSkill,
        max_speed: float = 0.15,
        tolerance: float = 0.004,
        min_weight: float = 0.1,
        timeout: float = 4.0,
        optimisation: Optimiser | None = None,
        touch: bool = True,
        roles: Mapping[str, str] | None = None,
    ) -> None:
        self.skill = skill
        self.touch = touch
        self.roles = None if roles is None else dict(roles)
        self.space = TaskSpace.parse(skill.task_space)
        self.max_speed, self.tolerance, self.min_weight, self.timeout = max_speed, tolerance, min_weight, timeout
        self.optimisation = optimisation
        self.optimised: OptimisedMovement | None = None
        self.name = f"learned {skill.name} in {skill.task_space}"
        self.objects: dict[str, str] = {}
        self.task: Position | None = None
        self.angle: ViewedAngle | None = None
        self.keep: list[tuple[Task, np.ndarray, float]] = []
        self.landing: tuple[float, float, float] | None = None
        self.end_spread = 0.0
        """[m] the GMR's largest standard deviation at its end: where the demonstrations ended."""
        self._start = 0.0

    def prepare(self, ctx: RobotContext) -> bool:
        """Bind the roles to their objects (`roles`, or those linked now), and plan the target from where the robot is.

        Returns False (with `failure` set) when a role has no object.
        """
        linked = ctx.pom.linked if self.roles is None else self.roles
        missing = [role for role in (self.space.point_object, self.space.frame_object) if linked.get(role) is None]
        if missing:
            self.task = None
            self.failure = f"{self.name}: no object is linked as {', '.join(missing)}"
            return False
        self.objects = {role: linked[role] for role in (self.space.point_object, self.space.frame_object)}
        point = feature_frame(self.objects[self.space.point_object], self.space.point_feature)
        frame = feature_frame(self.objects[self.space.frame_object], self.space.frame_feature)
        self.task = Position(point, relative_to=frame)
        if self.skill.orientation is not None:
            angle_space = TaskSpace.parse(self.skill.orientation.task_space)
            self.objects |= {role: linked[role] for role in (angle_space.point_object, angle_space.frame_object)}
            self.angle = ViewedAngle(self.objects[angle_space.point_object], self.objects[angle_space.frame_object],
                                     CAMERA_AXIS)
        self._plan(ctx)
        self.keep = self._keep_upright(ctx)
        self.landing = self._landing(ctx)
        return True

    def _landing(self, ctx: RobotContext) -> tuple[float, float, float] | None:
        """(sign, least height, reach) of the landing guard; None for a space that does not put a bottom on a top.

        The task's z times sign is the height [m] of the upper object's bottom over the
        lower one's top; the least height is the lower object's rim over its top plus
        `RIM_CLEARANCE`; within `reach` [m] of the final place horizontally the two can touch.
        """
        space = self.space
        if {space.point_feature, space.frame_feature} != {"bottom", "top"}:
            return None
        upper, lower = (space.point_object, space.frame_object) if space.point_feature == "bottom" else (
            space.frame_object, space.point_object)
        below, above = ctx.pom.description(self.objects[lower]), ctx.pom.description(self.objects[upper])
        rim = float(below.proxy.corners()[:, 2].max() - below.feature_point("top")[2])
        reach = _radius_about(below.proxy.corners(), below.feature_point("top")) + _radius_about(
            above.proxy.corners(), above.feature_point("bottom"))
        return (1.0 if space.point_feature == "bottom" else -1.0), max(rim, 0.0) + RIM_CLEARANCE, reach

    def _guarded(self, ctx: RobotContext, target: np.ndarray) -> np.ndarray:
        """The target (3,), lifted by the landing guard while the object is not yet over its place."""
        if self.landing is None:
            return target
        sign, least, reach = self.landing
        now = self.task.value(ctx.pom.tree)
        if not ALIGNED < np.linalg.norm(now[:2] - self.targets[-1, :2]) <= reach:
            return target
        return np.array([target[0], target[1], sign * max(sign * target[2], least)])

    def start(self, ctx: RobotContext) -> None:
        if not self.prepare(ctx):
            return
        if ctx.collision is not None:
            if self.touch:
                ctx.collision.ignore(*self.objects.values())
                for obj, other in itertools.permutations(self.objects.values()):
                    side = ctx.pom.holder(obj)
                    if side is not None:
                        ctx.collision.keep_apart(f"{side}_hand", other, within=APART)
            else:
                ctx.collision.keep_apart(*self.objects.values(), within=APART)
        ctx.say(f"{self.name}: {self.space.point_object} = {self.objects[self.space.point_object]}, "
                f"{self.space.frame_object} = {self.objects[self.space.frame_object]}, {self.duration:.1f} s")
        if self.optimisation is not None:
            self.optimised = self.optimisation(self, ctx)
            # A plan made ahead keeps its time base.
            self.clock = self.clock * float(self.optimised.knots[-1]) / self.duration
            before, after = self.optimised.before, self.optimised.after
            ctx.say(f"{self.name}: optimised {len(self.optimised.knots)} attractors, "
                    + ", ".join(f"{term} {before[term]:.3g} -> {after[term]:.3g}" for term in before))
        self._start = ctx.time

    def _plan(self, ctx: RobotContext) -> None:
        """The targets x*(t) (Q, 3) and weights (Q, 3) on the skill's time steps, and the movement's clock.

        `clock` (Q,) [s]: the movement time at each of the skill's steps, slower than the
        skill's where its target would move or turn faster than the robot may.

        With an angle model also the angle's, `angle_targets` (Q, 1) and `angle_weights` (Q, 1).
        """
        skill = self.skill
        period = skill.duration / (skill.time_steps - 1)
        series = skill.reproduce()
        self.targets, self.weights = self._faded(series, self.task.value(ctx.pom.tree))
        self.end_spread = float(np.sqrt(series.covariances[-1].diagonal().max()))
        stretch = np.linalg.norm(np.diff(self.targets, axis=0), axis=1) / (period * self.max_speed)
        if self.angle is not None:
            angle = self.angle.value(ctx.pom.tree)
            self.angle_targets, self.angle_weights = self._faded(skill.reproduce_angle(), angle)
            stretch = np.maximum(stretch, np.abs(np.diff(self.angle_targets[:, 0])) / (period * MAX_ANGLE_SPEED))
        self.clock = np.concatenate([[0.0], np.cumsum(period * np.maximum(stretch, 1.0))])

    def _faded(self, series: GaussianSeries, x0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The GMR means (Q, D) with the start offset x0 - mu(0) faded out by the spread, and the weights (Q, D).

        An axis on which the demonstrations disagree at the end about as much as at the
        start (`returns`: a pour that puts the bottle back where it stood) fades down to
        its narrowest spread and back in after it: the robot comes back by its own offset.
        """
        axis_spread = np.sqrt(np.einsum("tii->ti", series.covariances))  # (Q, D)
        narrowest = axis_spread.argmin(axis=0)  # (D,)
        least = axis_spread.min(axis=0)
        returns = axis_spread[-1] - least > RETURN_SHARE * (axis_spread[0] - least)
        floor = np.where(returns, least, axis_spread[-1])
        shrinks = axis_spread[0] - floor
        narrows = shrinks > SPREAD_FLOOR
        by_spread = np.clip((axis_spread - floor) / np.where(narrows, shrinks, 1.0), 0.0, 1.0)
        by_time = np.linspace(1.0, 0.0, len(axis_spread))[:, None]
        after = np.arange(len(axis_spread))[:, None] > narrowest
        going = np.minimum.accumulate(np.where(after, 0.0, by_spread), axis=0)
        coming = np.maximum.accumulate(np.where(after & returns, by_spread, 0.0), axis=0)
        fade = np.where(narrows, np.maximum(going, coming), by_time)
        offset = x0 - series.means[0]
        power = np.clip(np.abs(offset) / np.where(narrows, shrinks, np.inf), 1.0, MAX_POWER)
        weights = np.clip(axis_spread.min() / axis_spread, self.min_weight, 1.0)
        return series.means + fade**power * offset, weights

    def _keep_upright(self, ctx: RobotContext) -> list[tuple[Task, np.ndarray, float]]:
        """Both objects stay upright; held in both hands, `STEADY_ROLE`'s object also keeps its place (Fig. 8b).

        Optimised, upright is the smooth `Tilt` (the rollout must be differentiable),
        else the `Inclination` angle.
        """
        keep: list[tuple[Task, np.ndarray, float]] = []
        tilting = None if self.angle is None else self.angle.frame
        for obj in dict.fromkeys(self.objects.values()):
            if ctx.pom.holder(obj) is None:
                continue
            if obj == tilting:
                keep.append((Inclination(obj, reference_axis=tuple(CAMERA_AXIS)), IN_VIEW_PLANE, 1.0))
            else:
                keep.append((Tilt(obj), np.zeros(2), 1.0) if self.optimisation else (Inclination(obj), UPRIGHT, 1.0))
        if all(ctx.pom.holder(obj) is not None for obj in self.objects.values()):
            bottom = Position(feature_frame(self.objects[STEADY_ROLE], "bottom"))
            keep.append((bottom, ctx.pom.pose(bottom.frame)[:3, 3].copy(), 0.3))
        return keep

    @property
    def duration(self) -> float:
        """[s] how long the movement runs: the end of its clock."""
        return float(self.clock[-1])

    @property
    def driven(self) -> Task:
        """What the movement drives: the position task, stacked with the angle's if the skill has one.

        The optimisation shapes attractor vectors of this task.
        """
        return self.task if self.angle is None else Stacked(self.task, self.angle)

    def drive_at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """The driven task's target and weights at movement time t [s], shapes (3,) or (4,) with the angle.

        Optimised, the target is the attractor vectors interpolated between their knots.
        """
        weights = self._interpolate(self.weights, t)
        if self.angle is not None:
            weights = np.concatenate([weights, self._interpolate(self.angle_weights, t)])
        if self.optimised is not None:
            return interpolation_basis(self.optimised.knots, np.array([t]))[0] @ self.optimised.attractors, weights
        target = self._interpolate(self.targets, t)
        if self.angle is not None:
            target = np.concatenate([target, self._interpolate(self.angle_targets, t)])
        return target, weights

    def target_at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """x*(t) (3,) and its per-axis weights (3,) at movement time t [s] (clamped to the end)."""
        target, weights = self.drive_at(t)
        return target[:3], weights[:3]

    def skill_time(self, t: float | np.ndarray) -> float | np.ndarray:
        """The skill's time [s] at movement time t [s] (clamped to the ends), by the movement's clock."""
        return np.interp(t, self.clock, self.skill.times())

    def _interpolate(self, series: np.ndarray, t: float) -> np.ndarray:
        """Row of `series` (Q, D) at movement time t [s], linear between the skill's time steps, shape (D,)."""
        u = float(np.interp(t, self.clock, np.arange(len(series))))
        i = min(int(u), len(series) - 2)
        a = u - i
        return (1 - a) * series[i] + a * series[i + 1]

    def tick(self, ctx: RobotContext) -> Status:
        if self.task is None:
            return self.fail(ctx, self.failure.split(": ", 1)[-1])
        t = ctx.time - self._start
        drive, drive_weights = self.drive_at(t)  # once per period: position (3,), then the angle's
        target, weights = self._guarded(ctx, drive[:3]), drive_weights[:3]
        controller = ctx.controller
        # The optimised vectors were rolled out without the attractor's speed bound (the
        # smoothness term keeps them moderate), so they run with a loose one.
        max_speed = 2.0 * self.max_speed if self.optimised is None else 1.0
        controller.pursue(self.task, target, weight=weights, tolerance=self.tolerance, omega=OMEGA, max_speed=max_speed)
        if self.angle is not None:
            controller.pursue(self.angle, drive[3:], weight=drive_weights[3:], tolerance=ANGLE_TOLERANCE, omega=OMEGA,
                              max_speed=2.0 * MAX_ANGLE_SPEED)
        for task, value, weight in self.keep:
            controller.pursue(task, value, weight=weight, tolerance=0.05, max_speed=0.8)
        if t < self.duration:
            return Status.RUNNING
        if controller.converged(self.task.key) and (self.angle is None or controller.converged(self.angle.key)):
            self.stop(ctx)
            return Status.DONE
        if t > self.duration + self.timeout:
            error = controller.error(self.task.key)
            if error <= self.end_spread:
                ctx.say(f"{self.name}: {error * 1000:.1f} mm off after {self.duration + self.timeout:.1f} s, "
                        f"within where the demonstrations ended ({self.end_spread * 1000:.1f} mm)")
                self.stop(ctx)
                return Status.DONE
            return self.fail(ctx, f"{self.skill.task_space} still off by {error * 100:.1f} cm after "
                                  f"{self.duration + self.timeout:.1f} s")
        return Status.RUNNING

    def stop(self, ctx: RobotContext) -> None:
        """Drop the primitive's tasks (leaving its state, or done); the objects stay held."""
        if self.task is not None:
            # The two objects stay exempt from collision avoidance: they now touch, as they should.
            angle = () if self.angle is None else (self.angle.key,)
            ctx.controller.drop(self.task.key, *angle, *(task.key for task, _, _ in self.keep))
