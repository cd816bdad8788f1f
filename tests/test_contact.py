import dataclasses

import numpy as np
import pinocchio as pin
import pytest

from pp_pin import (
    ContactModel,
    CoulombFriction,
    GroundTruthDynamics,
    HuntCrossley,
    Plane,
    PowerLaw,
    ViscousFriction,
)
from pp_pin.contact import ContactState
from pp_pin.contact.contact_model import plane_under_tip
from pp_pin.exceptions import InfeasibleSpecificationError

H = 1e-7
LAWS = [
    PowerLaw(5000.0, 1.5),
    PowerLaw(2000.0, 2.0),
    PowerLaw(800.0, 1.0),
    HuntCrossley(5000.0, 1.5, 0.8),
]


@pytest.mark.parametrize("law", LAWS, ids=repr)
def test_force_law_derivatives_match_finite_differences(law, rng):
    for chi, chi_dot in zip(rng.uniform(1e-3, 2e-2, 10), rng.uniform(-0.5, 0.5, 10)):
        df_dchi = (law.force(chi + H, chi_dot) - law.force(chi - H, chi_dot)) / (2 * H)
        df_dv = (law.force(chi, chi_dot + H) - law.force(chi, chi_dot - H)) / (2 * H)
        assert law.stiffness(chi, chi_dot) == pytest.approx(df_dchi, rel=1e-6)
        assert law.damping(chi, chi_dot) == pytest.approx(df_dv, rel=1e-6, abs=1e-9)


@pytest.mark.parametrize("law", LAWS, ids=repr)
def test_force_law_is_zero_out_of_contact_and_inverts(law):
    assert law.force(-1e-3, 0.0) == 0.0 and law.stiffness(-1e-3) == 0.0
    for f in (0.5, 3.0, 40.0):
        assert law.force(law.penetration(f), 0.0) == pytest.approx(f, rel=1e-12)


def test_paper_penetration_for_three_newtons():
    """f(chi) = 5000 chi^1.5 = 3 N at chi = (3/5000)^(2/3) = 7.11 mm (spec §6)."""
    assert PowerLaw(5000.0).penetration(3.0) == pytest.approx(7.1138e-3, rel=1e-4)


def test_hunt_crossley_never_pulls():
    law = HuntCrossley(5000.0, 1.5, 2.0)
    assert law.force(0.01, -1.0) == 0.0  # 1 + d chi_dot < 0: the clamp
    assert law.force(0.01, 0.1) > law.force(0.01, 0.0)


def test_coulomb_friction_is_regularised_and_opposes_slip():
    friction = CoulombFriction(0.5, 1e-3)
    fast = friction.force(3.0, np.array([1.0, 0.0, 0.0]))
    np.testing.assert_allclose(fast, [-1.5, 0.0, 0.0], rtol=1e-12)  # μ f at ‖v‖ >> v_s
    slow = friction.force(3.0, np.array([0.0, 1e-6, 0.0]))
    np.testing.assert_allclose(slow, [0.0, -0.5 * 3.0 * 1e-6 / 1e-3, 0.0], rtol=1e-6)
    np.testing.assert_array_equal(friction.force(3.0, np.zeros(3)), np.zeros(3))
    np.testing.assert_allclose(
        ViscousFriction(2.0).force(3.0, np.array([0.1, 0.2, 0])), [-0.2, -0.4, 0.0]
    )


def test_contact_model_geometry_and_wrench():
    plane = Plane([0, 0, 0.1], [0, 0, -1])
    contact = ContactModel(plane, PowerLaw(5000.0), CoulombFriction(0.5, 1e-3), tip_radius=0.05)
    state = contact.evaluate(np.array([0.3, 0.2, 0.14]), np.array([1.0, 0.0, -0.01]), np.zeros(3))
    assert state.penetration == pytest.approx(0.01)
    assert state.penetration_rate == pytest.approx(0.01)  # moving down, into the table
    f = 5000 * 0.01**1.5
    assert state.normal_force == pytest.approx(f)
    np.testing.assert_allclose(state.point, [0.3, 0.2, 0.1])
    np.testing.assert_allclose(state.force, [-0.5 * f * np.tanh(1e3), 0, f], rtol=1e-12)


@pytest.mark.parametrize("friction", [CoulombFriction(0.5, 1e-3), ViscousFriction(2.0)], ids=repr)
def test_friction_acts_on_the_slip_of_the_contact_point(friction):
    """The slip is that of the contact point, v + ω × (c − p): a ball rolling on the plane
    (v = a ω_y along x, a = r − χ its lever) has none, one spun the other way slips at 2v;
    a spin about the normal moves the contact point not at all."""
    plane = Plane([0, 0, 0.1], [0, 0, -1])
    contact = ContactModel(plane, PowerLaw(5000.0), friction, tip_radius=0.05)
    p = np.array([0.3, 0.2, 0.14])  # χ = 0.01 m, lever a = 0.04 m
    a, spin = 0.04, 5.0
    rolling = contact.evaluate(p, np.array([a * spin, 0, 0]), np.array([0, spin, 0]))
    np.testing.assert_allclose(rolling.force[:2], 0.0, atol=1e-12)
    skidding = contact.evaluate(p, np.array([a * spin, 0, 0]), np.array([0, -spin, 0]))
    slip = np.array([2 * a * spin, 0.0, 0.0])
    np.testing.assert_allclose(skidding.force[:2], friction.force(skidding.normal_force, slip)[:2])
    assert skidding.force[0] < 0
    twisting = contact.evaluate(p, np.array([0.1, 0, 0]), np.array([0, 0, 7.0]))
    still = contact.evaluate(p, np.array([0.1, 0, 0]), np.zeros(3))
    np.testing.assert_allclose(twisting.force, still.force, rtol=1e-12)


@pytest.mark.parametrize("friction", [CoulombFriction(0.5, 1e-3), ViscousFriction(2.0)], ids=repr)
def test_no_force_at_all_out_of_contact(friction):
    contact = ContactModel(Plane([0, 0, 0.1], [0, 0, -1]), PowerLaw(5000.0), friction, 0.05)
    state = contact.evaluate(np.array([0.3, 0.2, 0.16]), np.array([1.0, 0.5, 0.2]), np.ones(3))
    assert state.penetration == pytest.approx(-0.01) and state.normal_force == 0.0
    np.testing.assert_array_equal(state.force, np.zeros(3))


def test_plane_under_tip_gives_the_requested_force():
    law = PowerLaw(5000.0)
    plane = plane_under_tip(np.array([0.8, 0.8, 0.0]), [0, 0, -1], 0.05, law, 3.0)
    contact = ContactModel(plane, law, None, 0.05)
    assert contact.evaluate(
        np.array([0.8, 0.8, 0.0]), np.zeros(3), np.zeros(3)
    ).normal_force == pytest.approx(3.0, rel=1e-12)


def test_plane_validation_and_tangent_basis():
    plane = Plane([0, 0, 0], [0, 0, -2])
    np.testing.assert_allclose(plane.normal, [0, 0, -1])
    np.testing.assert_allclose(plane.basis, [[1, 0], [0, 1], [0, 0]], atol=1e-15)
    tilted = Plane([0, 0, 0], [1, 0, -1], tangent=[0, 1, 0])
    basis = np.column_stack([tilted.basis, -tilted.normal])
    np.testing.assert_allclose(basis.T @ basis, np.eye(3), atol=1e-15)
    assert np.linalg.det(basis) == pytest.approx(1.0)
    with pytest.raises(
        InfeasibleSpecificationError, match=r"plane normal must be 3 finite numbers, not zero"
    ):
        Plane([0, 0, 0], [0, 0, 0])
    with pytest.raises(InfeasibleSpecificationError, match=r"plane point must be 3 finite numbers"):
        Plane([0, 0], [0, 0, 1])
    with pytest.raises(
        InfeasibleSpecificationError, match=r"tangent \[0.0, 0.0, 1.0\] is parallel"
    ):
        Plane([0, 0, 0], [0, 0, 1], tangent=[0, 0, 1])


def test_pure_force_at_frame_origin_equals_jacobian_transpose(paper_robot, rng):
    """Parity: fext on the parent joint for a force at the tip origin = aba(u + J_vᵀ f)."""
    dyn = GroundTruthDynamics(paper_robot)
    model, data = paper_robot.model, paper_robot.model.createData()
    for _ in range(5):
        q, dq, u = rng.normal(size=3), rng.normal(size=3), rng.normal(size=3)
        force = rng.normal(size=3) * 5
        dyn.contact_state(q, dq)
        state = ContactState(0.01, 0.0, 1.0, force, dyn.tip_position())  # a pure force at p_t
        ddq = dyn.acceleration(q, dq, u, state)
        J = pin.computeFrameJacobian(
            model, data, q, paper_robot.tip_frame_id, pin.LOCAL_WORLD_ALIGNED
        )[:3]
        np.testing.assert_allclose(ddq, pin.aba(model, data, q, dq, u + J.T @ force), atol=1e-9)


def test_contact_wrench_with_moment_equals_contact_point_jacobian(paper_robot, rng):
    """A force at the contact point (not the origin) = aba(u + J_cᵀ F) with J_c of that point."""
    plane = Plane([0, 0, -0.04], [0, 0, -1])
    dyn = GroundTruthDynamics(
        paper_robot, ContactModel(plane, PowerLaw(5000.0), CoulombFriction(0.5, 1e-2), 0.05)
    )
    model, data = paper_robot.model, paper_robot.model.createData()
    q = np.array([np.pi / 4, 0.7849, np.pi / 2])
    dq, u = rng.normal(size=3) * 0.1, rng.normal(size=3)
    state = dyn.contact_state(q, dq)
    lever = state.point - dyn.tip_position()
    assert state.normal_force > 0 and np.linalg.norm(np.cross(lever, state.force)) > 0
    ddq = dyn.acceleration(q, dq, u, state)
    J6 = pin.computeFrameJacobian(model, data, q, paper_robot.tip_frame_id, pin.LOCAL_WORLD_ALIGNED)
    r = state.point - data.oMf[paper_robot.tip_frame_id].translation
    Jc = J6[:3] - pin.skew(r) @ J6[3:]
    np.testing.assert_allclose(ddq, pin.aba(model, data, q, dq, u + Jc.T @ state.force), atol=1e-9)


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: PowerLaw(0.0), "contact stiffness k must be > 0, got 0.0"),
        (lambda: PowerLaw(5.0, 0.999), "power-law exponent n must be >= 1, got 0.999"),
        (lambda: HuntCrossley(5.0, 1.5, -1e-9), "Hunt-Crossley damping d must be >= 0"),
        (lambda: CoulombFriction(-1e-9), "friction coefficient mu must be >= 0"),
        (lambda: CoulombFriction(0.5, 0.0), "friction slip_velocity must be > 0 m/s, got 0.0"),
        (lambda: ViscousFriction(-0.5), "viscous friction coefficient must be >= 0 N s/m"),
        (
            lambda: ContactModel(Plane([0, 0, 0], [0, 0, -1]), PowerLaw(5.0), None, -1e-9),
            "tip radius must be >= 0 m",
        ),
    ],
)
def test_contact_parameters_are_validated(make, message):
    with pytest.raises(InfeasibleSpecificationError, match=message):
        make()


def test_the_limits_of_the_valid_ranges_are_valid():
    """A soft contact (k < 1), a linear law (n = 1), no damping, no friction, a point tip."""
    soft = PowerLaw(0.5, 1.0)
    assert soft.force(0.2) == pytest.approx(0.1) and soft.stiffness(0.2) == 0.5
    assert HuntCrossley(0.5, 1.0, 0.0).force(0.2, -3.0) == pytest.approx(0.1)
    assert CoulombFriction(0.0).slope(3.0) == 0.0 and ViscousFriction(0.0).slope(3.0) == 0.0
    contact = ContactModel(Plane([0, 0, 0], [0, 0, -1]), soft, None, 0.0)
    assert contact.penetration(np.array([0.0, 0.0, -0.01])) == pytest.approx(0.01)


@pytest.mark.parametrize("chi_dot", [-0.5, -0.6, -0.75, -1.0, -5.0])
def test_hunt_crossley_is_clamped_wherever_the_damping_would_pull(chi_dot):
    """d = 2 s/m: 1 + d χ̇ ≤ 0 for χ̇ ≤ −0.5 m/s, and no force, stiffness or damping there."""
    law = HuntCrossley(5000.0, 1.5, 2.0)
    assert law.force(0.01, chi_dot) == 0.0 and law.stiffness(0.01, chi_dot) == 0.0
    assert law.force(0.01, -0.49) > 0


def test_coulomb_friction_is_viscous_below_the_slip_velocity():
    """|dF/dv| at zero slip is the law's slope μ f / v_s, down to the tiniest slip."""
    friction = CoulombFriction(0.5, 1e-3)
    assert friction.slope(3.0) == pytest.approx(0.5 * 3.0 / 1e-3)
    for speed in (1e-6, 1e-13):
        force = friction.force(3.0, np.array([0.0, speed, 0.0]))
        np.testing.assert_allclose(force, [0.0, -friction.slope(3.0) * speed, 0.0], rtol=1e-6)
    assert CoulombFriction(0.5) == CoulombFriction(0.5, 1e-3)  # the documented default


def test_the_wrench_on_a_tilted_plane_with_a_spinning_tip(rng):
    """Any plane, any motion: the force is −f n plus the law's friction on the slip of the
    contact point c = p + (r − χ) n, v + ω × (c − p) without its normal part."""
    for friction in (CoulombFriction(0.5, 1e-3), ViscousFriction(2.0)):
        for _ in range(5):
            normal = rng.normal(size=3)
            normal /= np.linalg.norm(normal)
            plane = Plane(rng.normal(size=3), normal)
            contact = ContactModel(plane, PowerLaw(5000.0), friction, tip_radius=0.05)
            # χ = 0.01 m, somewhere on the plane
            p = plane.point - 0.04 * normal + 0.1 * np.cross(normal, rng.normal(size=3))
            v, w = rng.normal(size=3), rng.normal(size=3) * 5
            state = contact.evaluate(p, v, w)
            chi = normal @ (p - plane.point) + 0.05
            assert state.penetration == pytest.approx(chi) and chi > 0
            c = p + (0.05 - chi) * normal
            np.testing.assert_allclose(state.point, c, rtol=1e-12, atol=1e-15)
            slip = v + np.cross(w, c - p)
            slip -= (normal @ slip) * normal
            expected = -state.normal_force * normal + friction.force(state.normal_force, slip)
            np.testing.assert_allclose(state.force, expected, rtol=1e-10, atol=1e-12)


def test_contact_laws_are_immutable():
    plane = Plane([0, 0, 0], [0, 0, -1])
    for law in (
        PowerLaw(5.0),
        HuntCrossley(5.0, 1.5, 0.1),
        CoulombFriction(0.5),
        ViscousFriction(1.0),
        ContactModel(plane, PowerLaw(5.0)),
    ):
        with pytest.raises(dataclasses.FrozenInstanceError):
            law.tip_radius = 1.0


def test_hunt_crossley_damping_is_the_contact_force_rate_per_approach_speed(rng):
    """df/dχ̇ through the compiled contact geometry: χ̇ = nᵀv, so moving the tip faster into
    a tilted plane by h along its normal raises the normal force by HuntCrossley.damping
    times h (central differences), and sliding along the plane does not change it."""
    law = HuntCrossley(5000.0, 1.5, 0.8)
    plane = Plane([0.0, 0.0, 0.1], [1.0, 0.0, -1.0])
    contact = ContactModel(plane, law, None, tip_radius=0.05)
    n, radius = plane.normal, 0.05
    for chi, chi_dot in zip(rng.uniform(2e-3, 2e-2, 5), rng.uniform(-0.5, 0.5, 5)):
        p = plane.point + n * (chi - radius)
        v = chi_dot * n + plane.basis @ rng.normal(size=2)  # χ̇ plus a slide
        state = contact.evaluate(p, v, np.zeros(3))
        assert state.penetration == pytest.approx(chi) and state.penetration_rate == pytest.approx(
            chi_dot
        )
        faster = contact.evaluate(p, v + H * n, np.zeros(3)).normal_force
        slower = contact.evaluate(p, v - H * n, np.zeros(3)).normal_force
        rate = (faster - slower) / (2 * H)
        assert rate == pytest.approx(law.damping(chi, chi_dot), rel=1e-6)
        assert rate == pytest.approx(law.force(chi) * 0.8, rel=1e-6) and rate > 0
        sliding = contact.evaluate(p, v + 0.1 * plane.basis[:, 0], np.zeros(3)).normal_force
        assert sliding == pytest.approx(state.normal_force, rel=1e-12)


def test_coulomb_friction_depends_on_the_slip_speed_in_every_direction(rng):
    """F_t = −μ f tanh(‖s‖/v_s)/‖s‖ s for slips of any direction and size (one of ±1 along an
    axis leaves ‖s‖ unchanged by a wrong norm; these do not), against numpy's norm."""
    friction = CoulombFriction(0.5, 1e-3)
    for slip in (*rng.normal(size=(5, 3)) * [[0.3], [1e-2], [1e-3], [4e-4], [2.0]], [0, 0.3, 0.4]):
        slip = np.asarray(slip, dtype=float)
        speed = np.linalg.norm(slip)
        expected = -0.5 * 3.0 * np.tanh(speed / 1e-3) / speed * slip
        np.testing.assert_allclose(friction.force(3.0, slip), expected, rtol=1e-12)
