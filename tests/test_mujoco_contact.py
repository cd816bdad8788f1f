"""pp_pin's contact laws mapped to MuJoCo's soft contact (pp_pin.mujoco_plant.contact_mapping).

The mapping rests on one measured relation of MuJoCo 3.x: in a static press, with the direct
solref (−k, −b) and a constant impedance d, MuJoCo's normal force is f = k r / ((1 − d) Â).
It is measured here on a sphere resting on a plane, and the laws without a MuJoCo
counterpart are refused, naming their key.
"""

import numpy as np
import pytest

from pp_pin import ContactModel, CoulombFriction, HuntCrossley, Plane, PowerLaw
from pp_pin.contact import ViscousFriction
from pp_pin.exceptions import ScenarioError
from pp_pin.mujoco_plant import map_contact

mujoco = pytest.importorskip("mujoco")

PRESS = """
<mujoco><option timestep="0.001" integrator="implicitfast" cone="elliptic" gravity="0 0 -9.81"/>
<worldbody><geom name="plane" type="plane" size="0 0 1" contype="0" conaffinity="0"/>
<body name="ball" pos="0 0 0.1"><joint type="slide" axis="0 0 1"/>
<geom name="ball" type="sphere" size="0.1" mass="{mass}" contype="0" conaffinity="0"/>
<site name="zone" size="0.2"/></body></worldbody>
<contact><pair geom1="ball" geom2="plane" condim="{condim}" friction="0.3 0.3 0 0 0"
 solref="{solref}" solimp="{d} {d} 0.001 0.5 2"/></contact>
<sensor><touch site="zone"/></sensor></mujoco>
"""


def settle(mass: float, d: float, k: float, b: float, condim: int = 3):
    """A ball of ``mass`` resting on the plane: its penetration [m], force [N], Â [1/kg]."""
    model = mujoco.MjModel.from_xml_string(
        PRESS.format(mass=mass, condim=condim, solref=f"{-k} {-b}", d=d)
    )
    data = mujoco.MjData(model)
    for _ in range(5000):
        mujoco.mj_step(model, data)
    mujoco.mj_forward(model, data)
    contact = np.zeros(6)
    mujoco.mj_contactForce(model, data, 0, contact)
    return -data.qpos[0], data.sensordata[0], contact[0], model.body_invweight0[1, 0]


@pytest.mark.parametrize("mass", [0.5, 2.0])
@pytest.mark.parametrize("d", [0.5, 0.9, 0.99])
def test_a_static_press_gives_k_r_over_one_minus_d_times_the_inverse_weight(mass, d):
    k, b = 1e4, 300.0
    penetration, touch, normal, weight = settle(mass, d, k, b)
    assert weight == pytest.approx(1.0 / mass)
    assert touch == pytest.approx(mass * 9.81, rel=1e-6)  # the weight, balanced
    assert touch == pytest.approx(normal, rel=1e-12)  # the touch sensor is mj_contactForce's
    assert touch == pytest.approx(k * penetration / ((1.0 - d) * weight), rel=1e-4)


def contact(law, friction=None, radius=0.02):
    return ContactModel(Plane.horizontal(0.0), law, friction, radius)


def test_the_mapped_solref_reproduces_the_power_law_at_the_operating_force():
    law = PowerLaw(5000.0, 1.5)
    mapping = map_contact(contact(law, CoulombFriction(0.3, 1e-3)), 19.62, 0.9)
    assert mapping.operating_penetration == pytest.approx(law.penetration(19.62))
    assert mapping.stiffness == pytest.approx(19.62 / law.penetration(19.62))
    assert mapping.condim == 3 and mapping.friction[:2] == (0.3, 0.3)
    assert mapping.damping == 0.0
    k, _ = (-v for v in mapping.solref(1.0 / 2.0))
    b = 2.0 * np.sqrt(mapping.stiffness * 2.0) * (1.0 - 0.9) / 2.0  # critical: it settles
    penetration, touch, _, _ = settle(2.0, 0.9, k, b)
    assert touch == pytest.approx(19.62, rel=1e-5)
    # at the operating force MuJoCo's penetration is pp_pin's law's
    assert penetration == pytest.approx(law.penetration(19.62), rel=1e-3)


def test_hunt_crossley_damping_maps_to_d_times_the_operating_force():
    mapping = map_contact(contact(HuntCrossley(2e4, 1.0, 0.5)), 4.0, 0.9)
    assert mapping.stiffness == pytest.approx(2e4)  # linear: the secant is k
    assert mapping.damping == pytest.approx(0.5 * 4.0)
    assert mapping.solref(0.25) == pytest.approx((-2e4 * 0.1 * 0.25, -2.0 * 0.1 * 0.25))


def test_no_friction_is_a_frictionless_contact():
    assert map_contact(contact(PowerLaw(1e4, 1.0)), 3.0, 0.9).condim == 1


def test_viscous_friction_has_no_counterpart_and_names_its_key():
    with pytest.raises(ScenarioError, match=r"contact\.friction\.law: 'viscous'"):
        map_contact(contact(PowerLaw(1e4, 1.0), ViscousFriction(2.0)), 3.0, 0.9)


def test_a_point_tip_has_no_geom_and_names_its_key():
    with pytest.raises(ScenarioError, match=r"contact\.tip_radius"):
        map_contact(contact(PowerLaw(1e4, 1.0), radius=0.0), 3.0, 0.9)


@pytest.mark.parametrize("d", [1e-4, 0.5, 0.9])
@pytest.mark.parametrize("applied", [0.0, 30.0, -10.0])
def test_the_impedance_is_the_share_of_the_rigid_force_at_rest(d, applied):
    """At rest at penetration r under an applied force, MuJoCo's force is
    (1 − d) K r + d f_rigid, f_rigid = −a₀/Â the force that would stop the contact at once
    (a contact only pushes: never below 0). pp_pin's spring is d = 0."""
    mass, stiffness, r = 2.0, 1e4, 2e-3
    k = stiffness * (1.0 - d) / mass  # the mapping's k = K (1 − d) Â
    model = mujoco.MjModel.from_xml_string(PRESS.format(mass=mass, condim=1, solref=f"{-k} 0", d=d))
    data = mujoco.MjData(model)
    data.qpos[0] = -r  # the ball's centre r below its radius above the plane
    data.qfrc_applied[0] = applied
    mujoco.mj_forward(model, data)
    rigid = -data.qacc_smooth[0] * mass
    expected = max(0.0, (1.0 - d) * stiffness * r + d * rigid)
    assert data.sensordata[0] == pytest.approx(expected, rel=1e-6, abs=1e-9)
