"""Rotation vectors as matrices in plain floats, against scipy's `Rotation`."""

import numpy as np
from scipy.spatial.transform import Rotation

from tutelage.kinematics.rotations import rotation_vector_matrix


def test_a_rotation_vectors_matrix_is_scipys():
    """Tracker-sized noise, large turns, turns on either side of the 1e-3 rad series, half turns and none: the
    matrices scipy computes (bit for bit with the scipy this was written against; to 1e-15 with any)."""
    rng = np.random.default_rng(0)
    directions = rng.normal(size=(40, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    vectors = np.concatenate([rng.normal(0.0, 0.01, (300, 3)), rng.normal(0.0, 2.0, (300, 3)),
                              directions * np.repeat([0.999e-3, 1.001e-3, np.pi, 1e-12], 10)[:, None],
                              np.zeros((1, 3)), np.eye(3) * np.pi])
    got = np.array([rotation_vector_matrix(*vector) for vector in vectors.tolist()])
    np.testing.assert_allclose(got, Rotation.from_rotvec(vectors).as_matrix(), rtol=0.0, atol=1e-15)
    np.testing.assert_allclose(got @ got.transpose(0, 2, 1), np.broadcast_to(np.eye(3), got.shape), atol=1e-14)
