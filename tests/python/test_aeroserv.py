"""pytest for the Python package (run by ctest as python.pytest, and by hand:
``PYTHONPATH=build/python AEROSERV_BINARY_DIR=build /usr/bin/python3 -m pytest tests/python``)."""
import gc
import math
import os
import re
import subprocess

import numpy as np
import pytest

import aeroserv

SRC = os.environ.get("AEROSERV_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BIN = os.environ.get("AEROSERV_BINARY_DIR", os.path.join(SRC, "build"))
DEG = math.pi / 180
COARSE = {"mesh.n_surface": 48, "mesh.n_layers": 12, "mesh.first_height": 0.02}


@pytest.fixture(scope="module")
def coarse():
    """A 48 x 12 O-mesh about the NACA 64A006 (576 nodes)."""
    af = aeroserv.Airfoil("NACA64A006")
    return aeroserv.Mesh.generate(af, n_surface=48, n_layers=12, first_height=0.02)


def test_version_matches_the_library():
    assert aeroserv.__version__ == aeroserv.ffi.string(aeroserv.lib.aeroserv_version_string()).decode()
    assert re.match(r"^\d+\.\d+\.\d+$", aeroserv.__version__)


def test_two_flow_steps_on_a_coarse_mesh(coarse):
    flow = aeroserv.Flow(coarse, mach=0.7, alpha_deg=0.0)
    rep = flow.solve_steady(orders=3, max_iter=3000)
    assert rep["converged"] == 1 and rep["orders"] >= 3
    dt = 0.05
    for _ in range(2):
        r = flow.step_dual(dt, max_inner=40, orders=2)
        assert r["inner"] >= 1
    assert flow.time == pytest.approx(2 * dt, rel=1e-14)
    # the fields, straight from the library into NumPy, agree with each other: M = |u| / c
    f = flow.fields(("density", "velocity_x", "velocity_y", "pressure", "mach"))
    n = coarse.n_nodes
    assert all(v.shape == (n,) and np.all(np.isfinite(v)) for v in f.values())
    c = np.sqrt(1.4 * f["pressure"] / f["density"])
    np.testing.assert_allclose(np.hypot(f["velocity_x"], f["velocity_y"]) / c, f["mach"], rtol=1e-12)
    w = flow.state()
    np.testing.assert_allclose(w[0], f["density"], rtol=0, atol=0)
    # symmetric section at zero incidence: no lift, no moment
    loads = flow.loads
    assert abs(loads["cl"]) < 1e-8 and abs(loads["cm"]) < 1e-8 and loads["cd"] > 0
    out = np.empty(n)
    assert flow.field("mach", out=out) is out


def test_state_views_are_the_flows_memory(coarse):
    flow = aeroserv.Flow(coarse, mach=0.6)
    rho, mx, my, e = flow.state_view()
    x, y = flow.grid_view()
    assert not rho.flags.writeable and rho.shape == (coarse.n_nodes,)
    np.testing.assert_array_equal(np.stack([rho, mx, my, e]), flow.state())
    flow.step_dual(0.1, max_inner=5, orders=1)
    np.testing.assert_array_equal(rho, flow.state()[0])  # a view, stepped in place: no copy
    np.testing.assert_array_equal(x, flow.grid()[0])
    with pytest.raises(aeroserv.AeroservError, match="views of its arrays are alive"):
        flow.close()
    del flow
    gc.collect()
    assert np.isfinite(rho).all()  # the views keep the flow alive
    del rho, mx, my, e, x, y


def test_mesh_arrays(coarse, tmp_path):
    x, y = coarse.coords()
    t, nodes = coarse.cells()
    counts = coarse.counts
    assert x.shape == (counts["n_nodes"],) and nodes.shape == (counts["n_cells"], 4)
    assert nodes[:, :3].max() < counts["n_nodes"] and np.all(nodes[t == 0, 3] == -1)
    wall = coarse.wall_nodes()
    assert wall.size == counts["n_wall_nodes"] and np.all(np.hypot(x[wall] - 0.5, y[wall]) <= 0.5 + 1e-12)
    path = tmp_path / "m.vtu"
    coarse.write_vtu(path, {"r": np.hypot(x, y), "xy": np.stack([x, y], axis=1)})
    assert path.stat().st_size > 0
    with pytest.raises(ValueError):
        coarse.write_vtu(tmp_path / "bad.vtu", {"r": np.zeros(3)})


def test_linflutter_agrees_with_the_program():
    case = os.path.join(SRC, "cases", "demo_suppression.ini")
    out = subprocess.run([os.path.join(BIN, "aeroserv"), "linflutter", case, "--set", "output.png=false",
                          "--set", "output.dir=" + os.path.join(BIN, "tests", "python_linflutter")],
                         capture_output=True, text=True, check=True).stdout
    m = re.search(r"p-k method\s+U_f = ([0-9.]+), k_f = ([0-9.]+)", out)
    assert m, out
    r = aeroserv.linflutter(aeroserv.Case(case).linflutter_section())
    assert r["u_flutter"] == pytest.approx(float(m.group(1)), abs=6e-5)
    assert r["k_flutter"] == pytest.approx(float(m.group(2)), abs=6e-5)
    # Isogai's case A: the elastic axis ahead of the leading edge (a = -2) is a section like any other
    iso = aeroserv.linflutter(n_dof=2, a=-2.0, x_alpha=1.8, r_alpha2=3.48, omega_h_over_alpha=1.0, mu=60)
    iso_k = aeroserv.linflutter(method="k", n_dof=2, a=-2.0, x_alpha=1.8, r_alpha2=3.48, omega_h_over_alpha=1.0,
                                mu=60)
    assert iso["u_flutter"] == pytest.approx(iso_k["u_flutter"], rel=1e-6)
    g, f = aeroserv.pk_sweep([iso["u_flutter"] * 0.9, iso["u_flutter"] * 1.1], n_dof=2, a=-2.0, x_alpha=1.8,
                             r_alpha2=3.48, omega_h_over_alpha=1.0, mu=60)
    assert g.shape == (2, 2) and g[0].max() < 0 < g[1].max()


def _example_rows(text):
    rows = {}
    for line in text.splitlines():
        m = re.match(r"sample\s+(\d+)\s+(\w+)\s+([-+0-9.e]+)\s+([-+0-9.]+)\s+([-+0-9.]+)\s+([-+0-9.]+)", line)
        if m:
            rows[int(m.group(1))] = (m.group(2), float(m.group(3)), float(m.group(4)), float(m.group(6)))
    return rows


def test_closed_loop_with_a_python_law_is_the_c_program():
    """examples/closed_loop.c with its fixed-gain law against the same run from Python."""
    samples, sps, gain = 40, 4, 0.5
    out = subprocess.run([os.path.join(BIN, "examples", "closed_loop"), str(samples), str(sps), str(gain)],
                         capture_output=True, text=True, check=True).stdout
    ref = _example_rows(out)
    assert len(ref) == samples
    af = aeroserv.Airfoil("NACA64A006")
    mesh = aeroserv.Mesh.generate(af, n_surface=48, n_layers=12, first_height=0.02)
    flow = aeroserv.Flow(mesh, mach=0.85, moment_x=0.4, hinge_x=0.75)
    flow.solve_steady(orders=5)
    st = aeroserv.Structure(n_dof=2, a=-0.2, x_alpha=0.2, r_alpha2=0.3025, omega_h_ratio=0.3, mu=50, mach=0.85,
                            u_reduced=3.0)
    dfm = aeroserv.Deformer(mesh, pivot_x=0.4, hinge_x=0.75)
    seen = []

    def law(inp):
        seen.append((inp.k, inp.y_filtered, inp.u_prev, inp.beta_max))
        return -gain * inp.y_filtered

    run = aeroserv.ClosedLoop(flow, st, dfm, adaptive={"beta_max": 2 * DEG, "max_samples": samples},
                              control_law=law, steps_per_sample=sps, dual_max_inner=20, dual_orders=2)
    res = run.run()
    s = run.samples()
    assert len(s["k"]) == samples and res["samples"] == samples and res["steps"] == samples * sps
    for k in range(samples):
        phase, yf, cmd_deg, alpha_deg = ref[k]
        assert aeroserv.PHASE[int(s["phase"][k])] == phase
        assert s["y_filtered"][k] == pytest.approx(yf, rel=1e-4, abs=1e-14)
        assert s["command"][k] / DEG == pytest.approx(cmd_deg, abs=6e-5)
        assert s["alpha"][k] / DEG == pytest.approx(alpha_deg, abs=6e-5)
    # the law is asked once per sample after the learning period; its command is clamped
    learning = int(np.sum(s["phase"] == aeroserv.lib.AEROSERV_ADAPTIVE_LEARNING))
    assert [k for k, *_ in seen] == list(range(learning, samples))
    for k, yf, _, bmax in seen:
        assert bmax == pytest.approx(2 * DEG)
        assert s["command"][k] == pytest.approx(max(-bmax, min(bmax, -gain * yf)), abs=1e-15)
    assert res["verdict"] in aeroserv.VERDICT.values()
    c = run.convergence()
    assert len(c["inner"]) == samples * sps and np.all(c["known"] == 1)
    assert int(np.sum(c["inner"])) == res["inner_total"] and int(np.sum(c["at_cap"])) == res["unconverged"]


def test_a_failing_law_raises_its_exception(coarse):
    case = aeroserv.Case(os.path.join(SRC, "cases", "demo_suppression.ini"),
                         dict(COARSE, **{"control.samples": 30, "control.learning": 4, "control.disturb_after": 10,
                                         "control.dual_max_inner": 10, "steady.orders": 3}))

    def law(inp):
        if inp.k == 6:
            raise ZeroDivisionError("law failed at sample 6")
        return 0.0

    run = aeroserv.ClosedLoop.from_case(case, control_law=law)
    with pytest.raises(ZeroDivisionError, match="sample 6"):
        run.run()
    assert list(run.samples()["k"]) == list(range(6))  # the samples before the failing one are kept


def test_ensemble_of_seeds(coarse):
    """Two seeds' runs, added out of order: kept in seed order, the figures are theirs."""
    runs = {}
    for seed in (4, 3):
        case = aeroserv.Case(os.path.join(SRC, "cases", "demo_suppression.ini"),
                             dict(COARSE, **{"control.samples": 30, "control.learning": 4, "control.disturb_after": 10,
                                             "control.dual_max_inner": 10, "steady.orders": 3, "control.seed": seed}))
        runs[seed] = aeroserv.ClosedLoop.from_case(case)
        runs[seed].run()
    ens = aeroserv.Ensemble()
    for seed in (4, 3):
        ens.add(runs[seed], wall_s=1.0)
    with pytest.raises(aeroserv.AeroservError, match="added twice"):
        ens.add(runs[3])
    m = ens.members()
    assert len(ens) == 2 and [x["seed"] for x in m] == [3, 4]
    for x in m:
        r = runs[x["seed"]].result()
        assert x["envelope"]["last"] == r["envelope"]["last"] and x["verdict"] == r["verdict"]
        assert np.array_equal(x["period_max"], runs[x["seed"]].period_envelope())
        assert len(x["period_max"]) >= 2
    s = ens.summary()
    assert s["members"] == 2 and s["suppressed"] + s["not_suppressed"] + s["undecided"] == 2 and s["failed"] == 0
    assert s["wall_s"] == 2.0
    last = [x["envelope"]["last"] for x in m]
    assert s["last"]["mean"] == pytest.approx(np.mean(last), rel=1e-14)
    assert s["last"]["sd"] == pytest.approx(np.std(last, ddof=1), rel=1e-12)
    p = ens.periods()
    k = min(len(x["period_max"]) for x in m)
    assert np.array_equal(p["max"][:k], np.maximum(m[0]["period_max"][:k], m[1]["period_max"][:k]))
    assert list(p["n"][:k]) == [2] * k


def test_open_loop_from_a_case():
    case = aeroserv.Case(os.path.join(SRC, "cases", "demo_suppression.ini"),
                         dict(COARSE, **{"openloop.periods": 2, "openloop.steps_per_period": 16,
                                         "openloop.dual_max_inner": 10, "steady.orders": 3}))
    run = aeroserv.OpenLoop.from_case(case)
    res = run.run()
    h = run.history()
    assert res["steps"] == 32 and len(h["t"]) == 33
    assert not res["breakdown"] and res["unstable"] in (True, False)
    assert h["t"][-1] == pytest.approx(2 * 2 * math.pi / run.omega_alpha, rel=1e-12)
    q, qd = run.coupled.state()
    assert q[1] == pytest.approx(h["alpha"][-1], abs=0)
    # the initial plunge velocity of [openloop] hdot0 (c ω_α) in flow time: d(h/b)/dt = 2 hdot0 ω_α
    assert case.openloop_params().qdot0[0] == pytest.approx(2 * case["openloop.hdot0"] * run.omega_alpha)
    # each step's convergence: the records add up to the run's counts
    c = run.convergence()
    assert len(c["inner"]) == 33 and c["known"][0] == 0 and np.all(c["known"][1:] == 1)
    assert int(np.sum(c["inner"])) == res["inner_total"] and int(np.sum(c["at_cap"])) == res["unconverged"]
    assert int(np.sum(c["halved"])) == res["halved"] and np.all(c["entropy_redone"] >= 0)


def test_open_loop_breakdown_counts_unstable_when_it_grew():
    """Far above the flutter speed, with the inner scheme of 0.1-0.2 (20 LU-SGS sweeps to 2 orders,
    the JST switch of the iterate; the default Newton-Krylov survives this case, test_openloop.c),
    the response grows until the flow breaks down: run() raises, result() still judges the record
    (what aeroserv flutter and a search need)."""
    case = aeroserv.Case(os.path.join(SRC, "cases", "fig12_beta4_fail.ini"),
                         dict(COARSE, **{"structure.u_reduced": 6.0, "openloop.hdot0": -0.1, "openloop.periods": 20,
                                         "openloop.steps_per_period": 16, "openloop.dual_max_inner": 20,
                                         "openloop.dual_orders": 2, "openloop.dual_scheme": "lusgs",
                                         "flow.jst_switch": "current", "steady.orders": 5}))
    run = aeroserv.OpenLoop.from_case(case)
    with pytest.raises(aeroserv.AeroservError):
        run.run()
    res = run.result()
    assert res["breakdown"] and res["breakdown_growing"] and res["unstable"] is True
    assert 16 < res["steps"] < 320


def test_forced_pitch_oscillation():
    """AGARD CT5's motion on a coarse mesh, one cycle of 24 steps: the lift follows the pitch."""
    case = aeroserv.Case(os.path.join(SRC, "cases", "naca0012_ct5.ini"),
                         dict(COARSE, **{"motion.cycles": 1, "motion.steps_per_cycle": 24, "steady.orders": 3,
                                         "motion.dual_max_inner": 20}))
    run = aeroserv.Forced.from_case(case)
    cyc = run.run()
    h = run.history()
    assert run.steps_per_cycle == 24 and len(h["t"]) == 24 and len(cyc) == 1
    k, mach = case["motion.k"], case["flow.mach"]
    assert h["t"][-1] == pytest.approx(2 * math.pi / (2 * k * mach), rel=1e-12)  # omega = 2 k M
    assert np.max(h["alpha"]) == pytest.approx((0.016 + 2.51) * DEG, rel=0.01)
    cl = cyc[0]["cl"]
    assert 0.1 < cl["amplitude"] < 0.6 and abs(cl["mean"]) < 0.05  # lift slope about 2 pi / beta per rad
    assert run.unconverged >= 0 and run.halved >= 0
    c = run.convergence()
    assert len(c["inner"]) == 24 and np.all(c["known"] == 1) and np.all(c["inner"] >= 1)
    assert int(np.sum(c["at_cap"])) == run.unconverged and int(np.sum(c["halved"])) == run.halved


def test_flutter_search_brackets_a_boundary():
    s = aeroserv.FlutterSearch(u_low=1.0, u_high=4.0, tolerance=1e-3)

    def run_at(u):  # a synthetic section: damping crosses zero at U = 2.345
        zeta = 0.1 * (2.345 - u)
        return {"unstable": zeta < 0, "kind_code": aeroserv.lib.AEROSERV_RESPONSE_GROWING if zeta < 0
                else aeroserv.lib.AEROSERV_RESPONSE_DECAYING, "zeta": zeta, "omega": 0.7}

    r = s.search(run_at)
    assert r["status"] == "bracketed" and not r["static_divergence"]
    assert r["u_stable"] <= 2.345 <= r["u_unstable"] and r["u_unstable"] - r["u_stable"] <= 1e-3 * 2.345 + 1e-12
    # a run without a verdict (a breakdown that did not grow: unstable None) fails the search
    s = aeroserv.FlutterSearch(u_low=1.0, u_high=4.0, tolerance=1e-3)
    assert s.search(lambda u: {"unstable": None, "breakdown": True})["status"] == "failed"


def test_filter_is_the_analog_butterworth():
    f = aeroserv.Filter(kind="AEROSERV_FILTER_ANALOG_BUTTERWORTH", order=10, omega_c=2.0, dt=0.1)
    assert aeroserv.Params("filter", kind="analog_butterworth").kind == aeroserv.lib.AEROSERV_FILTER_ANALOG_BUTTERWORTH
    with pytest.raises(ValueError, match="kind: 'butter' is none of"):
        aeroserv.Params("filter", kind="butter")
    mag, _ = f.response(2.0)
    assert mag == pytest.approx(1 / math.sqrt(2), rel=1e-12)
    assert f.response(0.0)[0] == pytest.approx(1.0, rel=1e-12)
    # the step response settles at 1 (its slowest pole decays as exp(-omega_c sin(pi/20) t), 1e-13 at t = 100)
    y = [f.feed(1.0, 0.1) for _ in range(1000)]
    assert y[-1] == pytest.approx(1.0, abs=1e-10)


def test_bad_input_raises_with_the_library_text(coarse, tmp_path):
    with pytest.raises(aeroserv.AeroservError) as e:
        aeroserv.Flow(coarse, mach=-1)
    assert e.value.status == aeroserv.lib.AEROSERV_ERR_OUT_OF_RANGE and e.value.field == "mach"
    assert "mach = -1" in e.value.message and e.value.name == "AEROSERV_ERR_OUT_OF_RANGE"
    case = aeroserv.Case.from_string("[flow]\nmach = 0.8\n", "inline.ini")
    with pytest.raises(aeroserv.AeroservError) as e:
        case.set("flow.nonsense", 1)
    assert e.value.status == aeroserv.lib.AEROSERV_ERR_UNKNOWN_KEY
    with pytest.raises(aeroserv.AeroservError) as e:
        case.set("flow.mach", "fast")
    assert e.value.status == aeroserv.lib.AEROSERV_ERR_PARSE and "fast" in e.value.message
    bad = tmp_path / "bad.ini"
    bad.write_text("[flow]\nmach = 0.8\n[structure\n")
    with pytest.raises(aeroserv.AeroservError) as e:
        aeroserv.Case(str(bad))
    assert "bad.ini:3" in e.value.message
    with pytest.raises(aeroserv.AeroservError) as e:
        aeroserv.Mesh.read(str(tmp_path / "missing.su2"))
    assert "missing.su2" in e.value.message
    with pytest.raises(TypeError, match="no settable member 'machh'"):
        aeroserv.Flow(coarse, machh=0.8)
    # a refused case parameter names its case key
    c2 = aeroserv.Case.from_string("[structure]\nx_alpha = 0.6\nr_alpha2 = 0.25\n", "sec.ini")
    with pytest.raises(aeroserv.AeroservError) as e:
        aeroserv.ClosedLoop.from_case(c2)
    assert "sec.ini" in e.value.message and "r_alpha2" in e.value.message


def test_handles_are_freed_deterministically(coarse):
    af = aeroserv.Airfoil("NACA0012")
    mesh = aeroserv.Mesh.generate(af, n_surface=32, n_layers=8, first_height=0.02)
    with aeroserv.Flow(mesh, mach=0.5) as flow:
        with pytest.raises(aeroserv.AeroservError, match="close Flow first"):
            mesh.close()
        assert not flow.closed
    assert flow.closed
    with pytest.raises(aeroserv.AeroservError, match="closed"):
        flow.loads
    mesh.close()
    mesh.close()  # idempotent
    # and by the garbage collector, children before parents
    for _ in range(20):
        m = aeroserv.Mesh.generate(af, n_surface=32, n_layers=8, first_height=0.02)
        f = aeroserv.Flow(m, mach=0.5)
        del m, f
    gc.collect()


def test_the_docs_example_runs_as_written(tmp_path):
    """Every ```python block of docs/python.md, in order, from the repository root."""
    text = open(os.path.join(SRC, "docs", "python.md"), encoding="utf-8").read()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert blocks
    cwd = os.getcwd()
    os.chdir(SRC)
    try:
        env = {}
        for b in blocks:
            exec(compile(b, "docs/python.md", "exec"), env)
    finally:
        os.chdir(cwd)
    assert env["result"]["status"] == "bracketed"
