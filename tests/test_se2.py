import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from mprrt.se2 import compose, inverse, relative, wrap_angle

coord = st.floats(-100, 100, allow_nan=False)
angle = st.floats(-20, 20, allow_nan=False)
pose = st.tuples(coord, coord, angle).map(lambda t: np.array(t))


def same_pose(a, b, tol=1e-9):
    return np.allclose(a[..., :2], b[..., :2], atol=tol) and np.allclose(
        wrap_angle(a[..., 2] - b[..., 2]), 0, atol=tol
    )


@given(arrays(np.float64, 7, elements=st.floats(-1e3, 1e3, allow_nan=False)))
def test_wrap_angle_range_and_equivalence(a):
    w = wrap_angle(a)
    assert np.all(w >= -np.pi) and np.all(w < np.pi)
    assert np.allclose(np.cos(w), np.cos(a), atol=1e-9) and np.allclose(np.sin(w), np.sin(a), atol=1e-9)


def test_wrap_angle_pi_maps_to_minus_pi():
    assert wrap_angle(np.pi) == -np.pi
    assert wrap_angle(-np.pi) == -np.pi
    assert wrap_angle(np.nextafter(np.pi, 0)) < np.pi


@given(pose)
def test_inverse_is_identity(p):
    assert same_pose(compose(p, inverse(p)), np.zeros(3))
    assert same_pose(compose(inverse(p), p), np.zeros(3))


@given(pose, pose, pose)
def test_compose_is_associative(a, b, c):
    assert same_pose(compose(compose(a, b), c), compose(a, compose(b, c)), tol=1e-7)


@given(pose, pose)
def test_relative_round_trip(a, b):
    assert same_pose(compose(a, relative(a, b)), b, tol=1e-7)


def test_compose_known_values_and_broadcast():
    a = np.array([1.0, 2.0, np.pi / 2])
    b = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, np.pi]])
    out = compose(a, b)
    assert out.shape == (2, 3)
    assert np.allclose(out[0], [1.0, 3.0, np.pi / 2])
    assert np.allclose(out[1, :2], [0.0, 2.0]) and np.isclose(out[1, 2], -np.pi / 2)
