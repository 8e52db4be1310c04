"""lib's plants and controllers stepped from Python, against analytic values."""
import numpy as np
import pytest

import derrick


@pytest.fixture
def prototype():
    return derrick.Rig("prototype", pipes=0)


def test_hoist_holds_the_load_at_static_equilibrium(prototype):
    plant = derrick.HoistPlant(prototype)
    assert plant.state_names == ["drawworks_torque", "drawworks_torque_rate", "hook_position", "hook_speed"]
    x0 = plant.resting_state(position=-1.0)
    hold = plant.static_motor_torque(-1.0)
    assert x0[0] == pytest.approx(hold) and hold > 0
    # (3.19) at rest with the drum torque n/r·τD = Ws: no acceleration, and the state stays put.
    np.testing.assert_allclose(plant.derivative(x0, motor_command=hold), np.zeros(4), atol=1e-12)
    x = plant.step(x0, dt=1e-4, steps=1000, motor_command=hold)
    np.testing.assert_allclose(x, x0, atol=1e-12)


def test_hoist_free_fall_follows_3_19(prototype):
    """Drive off, brake released, from rest: v̇ = Ws/Me (3.19) with Ws = m·g·buoyancy and
    Me = m + n²·Id/r², so v(t) = a·t and x(t) = x0 + a·t²/2 while the mud friction (·v) is negligible."""
    plant = derrick.HoistPlant(prototype, ideal_actuator=True)
    x0 = np.array([0.0, 0.0, -1.0, 0.0])
    s = plant.signals(x0)
    ws, me, r = s["submerged_weight [N]"], s["equivalent_mass [kg]"], s["drum_radius [m]"]
    p = prototype.params
    # The load from the rig's constants: (3.5) mH = mT + mca(x), the hanging cable between none and
    # all of it (no mud on the prototype: BF = 1); (3.18) M = mH + n²·Id/r², Id at least the disk's
    # m·r_disk²; (3.4) r = R1 + the cable's layers.
    assert p["m_top"] * p["g"] <= ws <= (p["m_top"] + p["m_cable0"]) * p["g"]
    assert me - ws / p["g"] >= p["lines"] ** 2 * p["m_disk"] * p["r_disk"] ** 2 / r ** 2
    assert p["r1"] <= r <= p["r1"] + 2 * p["r_cable"] * p["layers"]
    a = ws / me
    assert 0 < a < p["g"]  # the drum's inertia slows the fall
    t = 0.05
    x = plant.step(x0, dt=1e-4, steps=500)
    assert x[3] == pytest.approx(a * t, rel=1e-3)
    assert x[2] - x0[2] == pytest.approx(a * t * t / 2, rel=1e-3)


def test_plant_rejects_a_wrong_state(prototype):
    with pytest.raises(ValueError, match="4 entries"):
        derrick.HoistPlant(prototype).derivative([0.0, 1.0])


def test_plant_refuses_non_finite_states_inputs_and_a_diverging_step(prototype):
    plant = derrick.HoistPlant(prototype)
    x0 = plant.resting_state(position=-1.0)
    with pytest.raises(ValueError, match=r"x\[2\] \(hook_position\) is nan"):
        plant.step([0.0, 0.0, float("nan"), 0.0], dt=1e-4)
    with pytest.raises(ValueError, match="motor_command is inf"):
        plant.step(x0, dt=1e-4, motor_command=float("inf"))
    with pytest.raises(ValueError, match="wob is nan"):
        plant.derivative(x0, wob=float("nan"))
    with pytest.raises(ValueError, match="finite dt"):
        plant.step(x0, dt=float("inf"))
    # dt = 1 s against the actuator's poles near -wn = -300 1/s (critically damped): RK4's real-axis
    # limit is 2.785/|λ| ≈ 9.3 ms, so the state blows up and the message says which step it allows.
    with pytest.raises(ValueError, match="not finite after step") as e:
        plant.step(x0, dt=1.0, steps=100, motor_command=5.0)
    limit = float(str(e.value).split("allows at most ")[1].split(" s")[0])
    assert 2.7 / 300 < limit < 2.8 / 300


def test_rig_overrides_and_errors():
    rig = derrick.Rig("field", pipes=100, params={"actuator_wn": 1.0e4})
    assert rig.params["actuator_wn"] == 1.0e4 and rig.pipes == 100
    with pytest.raises(ValueError, match="nonsense"):
        derrick.Rig("field", params={"nonsense": 1.0})
    with pytest.raises(ValueError, match="moon"):
        derrick.Rig("moon")


def test_pi_controller_integrates_as_its_discretisation(prototype):
    """PI of control/pi_controller.h: u_n = kp·e + ki·h·n·e for a constant error e (no saturation)."""
    kp, ki, h, e = -2.2, -22.0, 1e-3, 0.01
    c = derrick.Controller("pi", loop="vertical", sample_time=h, rig=prototype, numbers={"kp": kp, "ki": ki})
    u = [c.update(reference=e, measurement=0.0) for _ in range(5)]
    np.testing.assert_allclose(u, [kp * e + ki * h * n * e for n in range(1, 6)], rtol=1e-12)
    c.reset()
    assert c.update(reference=e, measurement=0.0) == pytest.approx(u[0], rel=1e-12)


def test_cpid_closes_the_prototype_loop(prototype):
    """Table 10.3's CPID holds the prototype hook at a 8 ft/min lowering reference, stepped from Python."""
    plant = derrick.HoistPlant(prototype)
    c = derrick.Controller("cpid", preset="prototype", loop="vertical", sample_time=1e-3, rig=prototype)
    x = plant.resting_state(-1.0)
    r = 8 * 0.3048 / 60
    for _ in range(2000):  # 2 s of 1-ms samples, 10 RK4 steps of 0.1 ms each
        u = c.update(reference=r, measurement=x[3], actuator_torque=x[0]) + plant.static_motor_torque(x[2])
        x = plant.step(x, dt=1e-4, steps=10, motor_command=u)
    assert x[3] == pytest.approx(r, rel=0.02)


def test_torsional_plant_spins_up():
    plant = derrick.TorsionalPlant(derrick.Rig("field", pipes=100), elements=1)
    assert plant.num_states == 6
    x = plant.step(np.zeros(6), dt=1e-5, steps=100, motor_command=1e4, on_bottom=False)
    assert x[3] > 0  # the top drive turns the way it is driven


def test_drilling_plant_is_the_hoist_and_the_string():
    """Off bottom, the drilling plant's hoist states move as the hoist alone does (3.5: the bit
    couples them only through the weight on bit), and its top drive as the torsional plant's."""
    rig = derrick.Rig("field", pipes=100)
    drilling = derrick.DrillingPlant(rig, elements=1)
    hoist, torsional = derrick.HoistPlant(rig), derrick.TorsionalPlant(rig, elements=1)
    assert drilling.state_names[:4] == hoist.state_names and drilling.num_states == 4 + torsional.num_states
    xh = hoist.resting_state(-10.0)
    x = np.concatenate([xh, np.zeros(torsional.num_states)])
    hold = hoist.static_motor_torque(-10.0)
    step = dict(dt=1e-5, steps=200)
    xd = drilling.step(x, drawworks_command=hold * 0.9, top_drive_command=1e4, on_bottom=False, **step)
    np.testing.assert_allclose(xd[:4], hoist.step(xh, motor_command=hold * 0.9, **step), rtol=1e-12, atol=1e-15)
    xt = torsional.step(np.zeros(torsional.num_states), motor_command=1e4, hook_speed=0.0, on_bottom=False, **step)
    np.testing.assert_allclose(xd[4:6], xt[:2], rtol=1e-12)  # the top-drive actuator


def test_controller_arguments_are_checked_as_a_job_table_is():
    rig = derrick.Rig("prototype", pipes=0)
    # An unknown type built an empty controller whose update() crashed the interpreter.
    with pytest.raises(ValueError, match=r"Controller\(type\): 'zzz' is not a controller type"):
        derrick.Controller("zzz", loop="vertical", sample_time=1e-3, rig=rig)
    with pytest.raises(ValueError, match=r"no controller to run"):
        derrick.Controller("none", loop="vertical", sample_time=1e-3, rig=rig)
    with pytest.raises(ValueError, match=r"Controller\(kp\): must be finite"):
        derrick.Controller("pi", numbers={"kp": float("nan"), "ki": 1.0}, rig=rig)
    with pytest.raises(ValueError, match=r"Controller\(zz\): is not a number of a pi controller"):
        derrick.Controller("pi", numbers={"kp": 1.0, "zz": 1.0}, rig=rig)


def test_rig_pipes_are_checked_as_a_job_checks_them():
    # 1e9 pipes were accepted (a job's [rig] pipes allows what the drawworks can hold at rest).
    with pytest.raises(ValueError, match=r"Rig\(pipes=\.\.\.\): 1e\+09 pipes are more than the field rig's drawworks"):
        derrick.Rig("field", pipes=10**9)
    with pytest.raises(ValueError, match=r"whole number of drill pipes"):
        derrick.Rig("field", pipes=10.5)
    assert derrick.Rig("field", pipes=100) is not None


def test_string_elements_are_bounded_as_a_job_bounds_sections():
    rig = derrick.Rig("field", pipes=100)
    for make in (derrick.TorsionalPlant, derrick.DrillingPlant):
        with pytest.raises(ValueError, match=r"expected 1 \.\.\. 100000 elements"):
            make(rig, elements=10**7)
