"""formopt.fastprop (compiled Stoermer-Cowell truth propagation) and formopt.jit.

Accuracy checks against formopt.propagate.propagate (cvodes Adams, tol 1e-13, ~0.2 mm over 5
orbits itself). No timing assertions: speed is measured by bench/bench_propagation.py.
"""
from fractions import Fraction

import casadi as ca
import numpy as np
import pytest

from formopt import fastprop, multistep, jit
from formopt.constants import Body, load_body
from formopt.elements import Chief, Elements
from formopt.frames import eci_to_lvlh, lvlh_to_eci
from formopt.models import get_model
from formopt.propagate import propagate

from .conftest import circular_chief

MM = 1e-6  # km


@pytest.fixture(scope="module", autouse=True)
def jit_cache(tmp_path_factory):
    """Compiled libraries go to a per-run directory (never the user's cache)."""
    mp = pytest.MonkeyPatch()
    mp.setenv("FORMOPT_CACHE_DIR", str(tmp_path_factory.mktemp("jit")))
    mp.delenv("FORMOPT_JIT", raising=False)
    yield
    mp.undo()


def cvodes(chief, x0, orbits, samples):
    spo = (samples - 1) / orbits
    return propagate(get_model("truth"), chief, x0, orbits, int(round(spo)), method="integrate")


def max_pos_err(a, b):
    return float(np.max(np.linalg.norm(a[:, :3] - b[:, :3], axis=1)))


# --------------------------------------------------------------------------- weights
def test_weights_known_values():
    assert fastprop.cowell_weights(3) == [Fraction(1, 12), Fraction(10, 12), Fraction(1, 12)]  # Numerov
    assert fastprop.stormer_weights(3) == [Fraction(13, 12), Fraction(-2, 12), Fraction(1, 12)]
    assert fastprop.stormer_weights(1) == [Fraction(1)]


@pytest.mark.parametrize("k", [3, 6, 9])
def test_weights_exact_for_polynomials(k):
    """sum_i q_i p(node_i) equals the defining integral for every polynomial of degree < k."""
    for deg in range(k):
        # a(s) = s^deg: int_{-1}^{1} (1 - |s|) s^deg ds
        hat = Fraction(2, (deg + 1) * (deg + 2)) if deg % 2 == 0 else Fraction(0)
        assert sum(w * Fraction(-i) ** deg for i, w in enumerate(fastprop.stormer_weights(k))) == hat
        assert sum(w * Fraction(1 - i) ** deg for i, w in enumerate(fastprop.cowell_weights(k))) == hat
        # int_{-1}^{0} (1 + s) s^deg ds
        vel = Fraction((-1) ** deg, (deg + 1) * (deg + 2))
        assert sum(w * Fraction(-i) ** deg for i, w in enumerate(fastprop.velocity_weights(k))) == vel


def test_gravity_matches_truth_model():
    r = ca.SX.sym("r", 3)
    p = ca.SX.sym("p", 3)
    from formopt.models.truth import gravity_sx

    f = ca.Function("g", [r, p], [fastprop.gravity(r, p[0], p[1], p[2]) - gravity_sx(r, p[0], p[1], p[2])])
    b = load_body("earth_jgm2")
    for rr in ([8000.0, 100.0, -3000.0], [-4000.0, 6000.0, 5000.0]):
        assert np.max(np.abs(np.array(f(rr, [b.mu, b.re, b.j2])))) < 1e-18


# --------------------------------------------------------------------------- single propagation
def test_ginn_deputies_match_cvodes(ginn):
    for dep in ginn.deputies:
        tr = fastprop.propagate_truth(ginn.chief, dep.lvlh, orbits=5, samples=201)
        ref = cvodes(ginn.chief, dep.lvlh, 5, 201)
        assert tr.method.startswith("sc10")
        assert tr.lvlh.shape == (201, 6) and tr.state.shape == (201, 12)
        np.testing.assert_allclose(tr.t, ref.t, rtol=0, atol=1e-9)
        np.testing.assert_allclose(tr.lvlh[0], dep.lvlh, atol=1e-12)
        assert max_pos_err(tr.lvlh, ref.lvlh) < 1 * MM
        assert np.max(np.abs(tr.lvlh[:, 3:] - ref.lvlh[:, 3:])) < 1e-9  # km/s


def test_eccentric_chief_with_j2_matches_cvodes(earth):
    chief = Chief.from_elements(earth, Elements(10000.0, 0.3, np.radians(50.0), 0.4, 1.0, 0.5))
    x0 = np.array([1.0, 5.0, 2.0, 0.0, -2.0 * chief.n * 1.0, 0.001])
    tr = fastprop.propagate_truth(chief, x0, orbits=5, samples=201)
    ref = cvodes(chief, x0, 5, 201)
    assert max_pos_err(tr.lvlh, ref.lvlh) < 1 * MM


def test_heo_pair_matches_cvodes():
    from formopt.problem import load_problem

    from .conftest import PROBLEMS

    P = load_problem(PROBLEMS / "heo_pair.yaml")
    tr = fastprop.propagate_truth(P.chief, P.deputies[0].lvlh, orbits=2, samples=201)
    ref = cvodes(P.chief, P.deputies[0].lvlh, 2, 201)
    assert max_pos_err(tr.lvlh, ref.lvlh) < 1 * MM


def test_two_body_and_other_bodies(earth_2b):
    mars = Body("mars_j2", mu=42828.37, re=3396.19, j2=1.96045e-3)
    norm = load_body("normalized")
    for body, r, x0, tol in (
        (earth_2b, 7000.0, [0.5, -1.0, 0.8, 0.0, 0.0, 0.0], 1e-6),
        (mars, 4000.0, [0.3, 1.0, -0.5, 1e-4, 0.0, 2e-4], 1e-6),
        (norm, 1.0, [1e-3, 0.0, 5e-4, 0.0, -2e-3, 0.0], 1e-10),
    ):
        chief = circular_chief(body, r=r, i_deg=60.0)
        tr = fastprop.propagate_truth(chief, x0, orbits=3, samples=121, tol_km=tol)
        ref = cvodes(chief, np.array(x0), 3, 121)
        scale = np.max(np.linalg.norm(ref.lvlh[:, :3], axis=1))
        assert max_pos_err(tr.lvlh, ref.lvlh) < max(tol, 1e-10 * scale), body.name


def test_two_body_closed_orbit(earth_2b):
    """J2 = 0, Keplerian: the chief returns to its initial state after whole periods."""
    chief = circular_chief(earth_2b, r=8000.0)
    tr = fastprop.propagate_truth(chief, [1.0, 0.0, 0.0, 0.0, -2 * chief.n, 0.0], orbits=2, samples=81)
    np.testing.assert_allclose(tr.eci_chief[-1, :3], chief.r, atol=1e-7)


def test_rate_ginn_frame(ginn):
    dep = ginn.deputies[0]
    tr = fastprop.propagate_truth(ginn.chief, dep.lvlh, orbits=1, samples=41, rate="ginn")
    assert tr.frame_rate == "ginn"
    rd, vd = lvlh_to_eci(ginn.chief.r, ginn.chief.v, dep.lvlh, ginn.chief.body, "ginn")
    np.testing.assert_allclose(tr.eci_deputy[0], np.r_[rd, vd], atol=1e-9)
    k = 17
    back = eci_to_lvlh(tr.eci_chief[k, :3], tr.eci_chief[k, 3:], tr.eci_deputy[k, :3], tr.eci_deputy[k, 3:],
                       ginn.chief.body, "ginn")
    np.testing.assert_allclose(tr.lvlh[k], back, atol=1e-12)


# --------------------------------------------------------------------------- batch
def test_batch_equals_single_and_cvodes(ginn):
    rng = np.random.default_rng(1)
    X0 = np.vstack([[d.lvlh for d in ginn.deputies],
                    ginn.deputies[0].lvlh + rng.normal(size=(3, 6)) * [0.2, 0.2, 0.2, 1e-4, 1e-4, 1e-4]])
    m = fastprop.steps_per_sample(ginn.chief, X0, 5, 2, 1e-6)
    final = fastprop.propagate_batch(ginn.chief, X0, 5)
    assert final.shape == (5, 6)
    for i, x0 in enumerate(X0):
        single = fastprop.propagate_truth(ginn.chief, x0, orbits=5, samples=2, steps=m)
        np.testing.assert_allclose(final[i], single.lvlh[-1], rtol=0, atol=1e-9)
    for i in (0, 1, 4):
        ref = cvodes(ginn.chief, X0[i], 5, 201)
        assert np.linalg.norm(final[i, :3] - ref.lvlh[-1, :3]) < 1 * MM


def test_batch_grid_odd_count_and_samples(ginn):
    X0 = np.array([d.lvlh for d in ginn.deputies] + [ginn.deputies[0].lvlh * 0.5])
    b = fastprop.propagate_batch_grid(ginn.chief, X0, orbits=1, samples=11)
    assert b.lvlh.shape == (3, 11, 6) and b.eci_chief.shape == (11, 6)
    tr = fastprop.propagate_truth(ginn.chief, X0[2], orbits=1, samples=11, steps=b.steps_per_sample)
    np.testing.assert_allclose(b.lvlh[2], tr.lvlh, rtol=0, atol=1e-9)
    np.testing.assert_allclose(b.eci_chief, tr.eci_chief, rtol=0, atol=1e-9)


# --------------------------------------------------------------------------- compiled vs not
def test_uncompiled_fallback_same_numbers(ginn, monkeypatch):
    dep = ginn.deputies[1]
    a = fastprop.propagate_truth(ginn.chief, dep.lvlh, orbits=1, samples=21, steps=2)
    b = fastprop.propagate_truth(ginn.chief, dep.lvlh, orbits=1, samples=21, steps=2, use_jit=False)
    monkeypatch.setenv("FORMOPT_JIT", "0")
    c = fastprop.propagate_truth(ginn.chief, dep.lvlh, orbits=1, samples=21, steps=2)
    assert a.method == "sc10-compiled" and b.method == "sc10" and c.method == "sc10"
    np.testing.assert_allclose(a.state, b.state, rtol=0, atol=1e-9)
    np.testing.assert_allclose(a.lvlh, b.lvlh, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(b.state, c.state)


def test_jit_cache_and_missing_compiler(tmp_path, monkeypatch):
    monkeypatch.setenv("FORMOPT_CACHE_DIR", str(tmp_path))
    x = ca.SX.sym("x", 2)
    f = ca.Function("jit_probe", [x], [ca.sin(x) * 3])
    g = jit.compiled(f)
    assert g is not f
    libs = list(tmp_path.glob("jit_probe_*.so"))
    assert len(libs) == 1 and not list(tmp_path.glob("*.c")) and not list(tmp_path.glob("*.tmp"))
    np.testing.assert_allclose(np.array(g([0.1, 0.2])).ravel(), 3 * np.sin([0.1, 0.2]))
    assert jit.compiled(f) is g  # in-process cache
    monkeypatch.setattr(jit, "find_compiler", lambda: None)
    h = ca.Function("jit_probe2", [x], [x * 2])
    jit._WARNED.clear()
    with pytest.warns(RuntimeWarning, match="no C compiler"):
        assert jit.compiled(h) is h


# --------------------------------------------------------------------------- inputs and step count
def test_bad_inputs(ginn):
    ch, x0 = ginn.chief, ginn.deputies[0].lvlh
    with pytest.raises(ValueError, match="x0_lvlh must have 6"):
        fastprop.propagate_truth(ch, x0[:5])
    with pytest.raises(ValueError, match="orbits must be"):
        fastprop.propagate_truth(ch, x0, orbits=0)
    with pytest.raises(ValueError, match="orbits must be"):
        fastprop.propagate_truth(ch, x0, orbits=-1.0)
    with pytest.raises(ValueError, match="samples must be"):
        fastprop.propagate_truth(ch, x0, samples=1)
    with pytest.raises(ValueError, match="rate must be"):
        fastprop.propagate_truth(ch, x0, rate="hill")
    with pytest.raises(ValueError, match="tol_km must be"):
        fastprop.propagate_truth(ch, x0, tol_km=0.0)
    with pytest.raises(ValueError, match="order must be"):
        fastprop.propagate_truth(ch, x0, order=5)
    with pytest.raises(ValueError, match=r"X0_lvlh must have shape \(N, 6\)"):
        fastprop.propagate_batch(ch, np.zeros((3, 5)), 5)
    with pytest.raises(ValueError, match=r"X0_lvlh must have shape \(N, 6\)"):
        fastprop.propagate_batch(ch, x0, 5)
    with pytest.raises(ValueError, match="orbits must be"):
        fastprop.propagate_batch(ch, x0[None, :], 0)
    with pytest.raises(ValueError, match="must be finite"):
        fastprop.propagate_truth(ch, np.r_[x0[:5], np.nan])
    with pytest.raises(ValueError, match="must be finite"):
        fastprop.propagate_batch(ch, np.full((2, 6), np.inf), 1)


def test_step_count_grows_with_accuracy_eccentricity_span(ginn):
    n = fastprop.steps_per_orbit
    assert n(0.0, 5, 10.0, 1e-6) < n(0.0, 5, 10.0, 1e-8) < n(0.0, 5, 1000.0, 1e-8)
    assert n(0.0, 5, 10.0, 1e-6) < n(0.3, 5, 10.0, 1e-6) < n(0.8, 5, 10.0, 1e-6)
    assert n(0.0, 1, 10.0, 1e-6) < n(0.0, 5, 10.0, 1e-6) < n(0.0, 30, 10.0, 1e-6)
    assert n(0.0, 5, 10.0, 1e-6) == pytest.approx(fastprop.N_REF[10] * fastprop.SAFETY ** (1 / 7), rel=0.05)
    # the step divides the sample interval: 1001 samples over 5 orbits need no sub-steps
    assert fastprop.steps_per_sample(ginn.chief, ginn.deputies[0].lvlh, 5, 1001, 1e-6) == 1


# --------------------------------------------------------------------------- weight table, chunk kernels
def test_weight_table_regenerates_from_the_exact_rationals():
    """The tabulated weights are exactly what lagrange_weights computes (regenerated here)."""
    assert multistep.exact_weight_table() == multistep.WEIGHT_TABLE
    for order in fastprop.ORDERS:
        k = order - 1
        assert fastprop.stormer_weights(k) == multistep.stormer_exact(k)
        assert fastprop.cowell_weights(k + 1) == multistep.cowell_exact(k + 1)
        assert fastprop.start_weights(k) == multistep.start_exact(k)
    assert fastprop.stormer_weights(4) == multistep.stormer_exact(4)   # not tabulated: computed


@pytest.mark.parametrize("orbits, samples, steps", [(5, 1001, None), (2, 41, 12), (1, 7, 3)])
def test_chunk_engine_gives_the_span_kernels_numbers(ginn, orbits, samples, steps):
    """engine="chunk" (fixed-chunk kernels, any span and step) reproduces the span kernels bit for
    bit, error estimate included (m <= and > the unrolled block; overshoot of the last chunk)."""
    chief, x = ginn.chief, ginn.deputies[0].lvlh
    a = fastprop.propagate_truth(chief, x, orbits, samples, steps=steps)
    b = fastprop.propagate_truth(chief, x, orbits, samples, steps=steps, engine="chunk")
    assert np.array_equal(a.lvlh, b.lvlh) and np.array_equal(a.state, b.state)
    assert a.integration_error_km == b.integration_error_km and a.method == b.method


def test_run_uniform_sampling_and_bad_arguments(ginn):
    chief = ginn.chief
    d, dv = fastprop._lvlh_offsets(chief, np.asarray(ginn.deputies[1].lvlh)[None], "exact")
    x0 = np.concatenate([chief.r, chief.v, d[0], dv[0]])
    b = chief.body
    n = fastprop.CHUNK_BIG_STEPS + 3 * fastprop.CHUNK_STEPS + 7   # big, small and a partial chunk
    every1, _ = fastprop.run_uniform(x0, (b.mu, b.re, b.j2), 7.0, n, 1)
    every3, _ = fastprop.run_uniform(x0, (b.mu, b.re, b.j2), 7.0, n - n % 3, 3)
    assert every1.shape == (n + 1, 12) and np.array_equal(every1[0], x0)
    assert np.array_equal(every1[:n - n % 3 + 1:3], every3)
    with pytest.raises(ValueError):
        fastprop.run_uniform(x0, (b.mu, b.re, b.j2), 7.0, 10, 3)
    with pytest.raises(ValueError):
        fastprop.propagate_truth(chief, ginn.deputies[0].lvlh, 1, 11, engine="bogus")


def test_chunk_kernels_found_on_disk_by_name_without_building(ginn, monkeypatch):
    """A second process (here: the in-process cache emptied) loads the compiled chunk kernels by
    their name (code_stamp) without building the Functions; a pruned library is rebuilt."""
    chief, x = ginn.chief, ginn.deputies[0].lvlh
    a = fastprop.propagate_truth(chief, x, 1, 51, engine="chunk")
    if not a.method.endswith("compiled"):
        pytest.skip("no C compiler")
    fastprop._KERNELS.clear()

    def boom(*args, **kw):
        raise AssertionError("built although the library is on disk")

    with monkeypatch.context() as mp:
        mp.setattr(fastprop, "_start_function", boom)
        mp.setattr(fastprop, "_chunk_function", boom)
        b = fastprop.propagate_truth(chief, x, 1, 51, engine="chunk")
    assert np.array_equal(a.state, b.state) and b.method == a.method
    stamp = fastprop.code_stamp()
    libs = sorted(jit.cache_dir().glob(f"sc10r_start_c2_{stamp}_*.so"))
    assert libs   # (an earlier test in the same cache may have left a second key of this name)
    for lib in libs:
        lib.unlink()
    fastprop._KERNELS.clear()
    jit._LOADED.clear()   # (a new process: jit's in-process cache would still hold the library)
    c = fastprop.propagate_truth(chief, x, 1, 51, engine="chunk")
    assert np.array_equal(a.state, c.state) and len(list(jit.cache_dir().glob(f"sc10r_start_c2_{stamp}_*.so"))) == 1


def test_chunk_engine_uncompiled_same_numbers(ginn):
    a = fastprop.propagate_truth(ginn.chief, ginn.deputies[0].lvlh, 1, 101, engine="chunk")
    b = fastprop.propagate_truth(ginn.chief, ginn.deputies[0].lvlh, 1, 101, engine="chunk", use_jit=False)
    assert b.method == "sc10" and np.array_equal(a.state, b.state)
    assert a.integration_error_km == b.integration_error_km
