"""The POM shows what the encoders sensed; the controller commands a configuration of its own."""

import numpy as np
import pinocchio as pin

from tutelage.architecture.stacking_run import prepare_scripted_stacking
from tutelage.kinematics.tree import KinematicTree, RobotKinematics
from tutelage.sequencing.primitive import Status


def test_the_pom_shows_the_encoders_pose_after_every_control_step():
    """Through a reach and a grasp up to the lift's plan: primitives plan and check convergence in between."""
    session, sequence, _ = prepare_scripted_stacking("one", seed=0, echo=None)
    pom, world = session.pom, session.world
    encoders = KinematicTree(RobotKinematics(pom.robot.description))
    order = [world.joint_names.index(name) for name in pom.robot.joint_names]
    links = [f.name for f in pom.robot.model.frames if f.type == pin.FrameType.BODY]
    apart = 0.0

    def check() -> None:
        nonlocal apart
        sensed = world.joint_positions()[order]
        encoders.update(sensed)
        for link in links:
            np.testing.assert_allclose(pom.pose(link), encoders.pose(link), atol=1e-12, err_msg=link)
        apart = max(apart, float(np.abs(session.controller.q - sensed).max()))

    sequence.start(session.ctx)
    check()
    lift = next(i for i, step in enumerate(sequence.steps) if step.name.startswith("lift"))
    while sequence.index < lift and session.world.time < 20.0:
        assert sequence.tick(session.ctx) is Status.RUNNING, sequence.failure
        check()
        session.tick()
        check()
    assert sequence.index == lift, "the reach and grasp are done, the lift planned"
    assert apart > 1e-3, "commanded and sensed joint angles differ, so the memory could have shown the wrong ones"
