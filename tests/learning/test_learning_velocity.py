"""The log map behind the angular velocities equals scipy's rotation vectors."""

import numpy as np
from scipy.spatial.transform import Rotation

from tutelage.learning.velocity import log_rotations


def test_log_map_matches_scipy_below_pi():
    rotations = Rotation.from_rotvec(Rotation.random(500, random_state=3).as_rotvec() * 0.95)
    assert np.allclose(log_rotations(rotations.as_matrix()), rotations.as_rotvec(), atol=1e-9)


def test_log_of_the_identity_is_zero():
    assert np.array_equal(log_rotations(np.eye(3)[None]), np.zeros((1, 3)))
