"""MRP algebra: round trips, shadow sets, composition, relative attitude, principal angle (property tests)."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from attitude_rl.dynamics import mrp

finite = st.floats(-1.0, 1.0, allow_nan=False)
vec = st.tuples(finite, finite, finite).map(np.array)
angle = st.floats(0.0, np.pi * 0.999)


def axis_angle(v, a):
    n = np.linalg.norm(v)
    axis = v / n if n > 1e-3 else np.array([0.0, 0.0, 1.0])
    return mrp.mrp_from_axis_angle(axis, a), axis


def same_attitude(s1, s2, tol=1e-9):
    np.testing.assert_allclose(mrp.mrp_to_dcm(s1), mrp.mrp_to_dcm(s2), atol=tol)


@settings(max_examples=200, deadline=None)
@given(vec, angle)
def test_round_trips(v, a):
    s, _ = axis_angle(v, a)
    C = mrp.mrp_to_dcm(s)
    np.testing.assert_allclose(C @ C.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(C) > 0
    np.testing.assert_allclose(mrp.dcm_to_mrp(C), s, atol=1e-9)
    q = mrp.mrp_to_quat(s)
    np.testing.assert_allclose(np.linalg.norm(q), 1.0, atol=1e-12)
    np.testing.assert_allclose(mrp.quat_to_mrp(q), s, atol=1e-12)
    np.testing.assert_allclose(mrp.dcm_to_quat(C), q, atol=1e-9)


@settings(max_examples=200, deadline=None)
@given(vec, st.floats(0.05, np.pi * 0.999))
def test_shadow_set_is_same_attitude(v, a):
    s, _ = axis_angle(v, a)
    sh = mrp.mrp_shadow(s)
    same_attitude(s, sh)
    assert np.linalg.norm(sh) >= 1.0 - 1e-12
    np.testing.assert_allclose(mrp.mrp_short(sh), s, atol=1e-12)
    np.testing.assert_allclose(mrp.principal_angle(sh), a, atol=1e-9)


@settings(max_examples=200, deadline=None)
@given(vec, angle, vec, angle)
def test_composition_and_relative(v1, a1, v2, a2):
    s_BN, _ = axis_angle(v1, a1)
    s_FB, _ = axis_angle(v2, a2)
    s_FN = mrp.mrp_add(s_BN, s_FB)
    np.testing.assert_allclose(mrp.mrp_to_dcm(s_FN), mrp.mrp_to_dcm(s_FB) @ mrp.mrp_to_dcm(s_BN), atol=1e-9)
    assert np.linalg.norm(s_FN) <= 1.0 + 1e-12
    # relative attitude: [BR] = [BN][RN]^T, and sub undoes add
    s_BR = mrp.mrp_sub(s_FN, s_BN)
    same_attitude(s_BR, s_FB, tol=1e-8)
    C_BR = mrp.mrp_to_dcm(s_FN) @ mrp.mrp_to_dcm(s_BN).T
    np.testing.assert_allclose(mrp.mrp_to_dcm(s_BR), C_BR, atol=1e-9)


@settings(max_examples=200, deadline=None)
@given(vec, angle)
def test_principal_angle(v, a):
    s, axis = axis_angle(v, a)
    np.testing.assert_allclose(mrp.principal_angle(s), a, atol=1e-10)
    # the rotation axis is the DCM's eigenvector with eigenvalue 1; trace gives the angle
    C = mrp.mrp_to_dcm(s)
    np.testing.assert_allclose(C @ axis, axis, atol=1e-10)
    np.testing.assert_allclose(np.arccos(np.clip((np.trace(C) - 1) / 2, -1, 1)), a, atol=1e-6)


def test_kinematics_matches_finite_difference():
    s = np.array([0.1, -0.2, 0.3])
    w = np.array([0.01, 0.02, -0.03])
    h = 1e-6
    # propagate the DCM with C_dot = -[w~] C and compare with the MRP rate
    C = mrp.mrp_to_dcm(s)
    C2 = (np.eye(3) - h * mrp.tilde(w)) @ C
    fd = (mrp.dcm_to_mrp(C2) - s) / h
    np.testing.assert_allclose(mrp.mrp_rate(s, w), fd, atol=1e-7)
