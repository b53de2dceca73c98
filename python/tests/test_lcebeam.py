"""The Python package against the command line ($LCE_BIN, default ../bin/lcebeam): the same
settings give the same history bit for bit as history.tsv, the same messages for bad
input, the same eigenvalues and critical J; every call, bad input included; two runs at
once give the bits of serial runs and run without the GIL; Ctrl-C stops a run after a
whole step and leaks nothing."""
import concurrent.futures
import ctypes
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import lcebeam
from lcebeam import _lib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
BIN = os.environ.get("LCE_BIN", os.path.join(ROOT, "bin", "lcebeam"))


def cli(*args, ok=True):
    """Run the program from the repository root: (exit status, stderr)."""
    p = subprocess.run([BIN, *args], cwd=ROOT, capture_output=True, text=True)
    if ok:
        assert p.returncode == 0, p.stderr
    return p.returncode, p.stderr


def cli_message(*args):
    """The one line the program prints for bad input, without "lcebeam: "."""
    rc, err = cli(*args, ok=False)
    assert rc == 2, err
    line = err.strip().splitlines()[-1]
    assert line.startswith("lcebeam: ")
    return line[len("lcebeam: "):]


def read_tsv(path):
    """A table of the run folder: (column names, float64 rows); %.17g reads back exactly."""
    with open(path) as f:
        names = f.readline()[2:].rstrip("\n").split("\t")
        rows = [[float(x) for x in line.split("\t")] for line in f if not line.startswith("#")]
    return names, np.array(rows, dtype=np.float64)


def same_bits(a, b):
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    assert a.shape == b.shape
    nan = np.isnan(a)
    assert (nan == np.isnan(b)).all()
    assert (a[~nan].view(np.uint64) == b[~nan].view(np.uint64)).all()


@pytest.fixture(autouse=True)
def no_leak():
    """Every test frees what it made: the library holds no block after it."""
    import gc
    gc.collect()
    before = lcebeam.live_blocks()
    yield
    gc.collect()
    assert lcebeam.live_blocks() == before


def test_version_keys_scenes():
    assert lcebeam.version() == open(os.path.join(ROOT, "VERSION")).read().strip()
    keys = lcebeam.keys()
    rc, _ = cli("keys")
    params = subprocess.run([BIN, "params", "data/bend.scene"], cwd=ROOT, capture_output=True, text=True).stdout
    listed = [line.split(" = ")[0] for line in params.splitlines() if " = " in line and not line.startswith("#")]
    assert list(keys) == listed           # every key, in the table's order
    assert keys["J"]["unit"] == "W/m^2" and keys["J"]["kind"] == "real"
    assert keys["bc"]["words"] == ["clamped-clamped", "clamped-free"]
    assert keys["n_s"]["kind"] == "int" and isinstance(keys["n_s"]["default"], int)
    assert "bend" in lcebeam.scenes()


def test_scene_load_set_get(tmp_path):
    a, b = lcebeam.load("bend"), lcebeam.load(os.path.join(ROOT, "data", "bend.scene"))
    assert a.text == b.text and a.name == b.name == "bend"
    assert a.get("J") == 400.0 and a["n_s"] == 6 and a["bc"] == "clamped-free"
    a.set(J=800, inertia=True, bc="clamped-clamped")
    assert a["J"] == 800.0 and a["inertia"] == "on" and a["bc"] == "clamped-clamped"
    a["J"] = 1e-3
    assert a["J"] == 1e-3
    c = a.copy().set(J=5)
    assert a["J"] == 1e-3 and c["J"] == 5
    d = lcebeam.load_string("J = 3\n", name="mine.scene")
    assert d.name == "mine" and d["J"] == 3
    assert lcebeam.Scene().name == "scene"
    with pytest.raises(KeyError):
        a.get("nope")
    # the unit-slip warning, as the program says it
    assert lcebeam.load("bend").set(T_env=23).warnings == [
        "T_env = 23 K is below 150 K: kelvin? (if Celsius was meant, T_env = 296.15)"]


@pytest.mark.parametrize("kv", ["Jx=3", "J=-5", "J=abc", "bc=clamped", "n_s=2.5"])
def test_bad_key_or_value_is_the_cli_message(kv):
    want = cli_message("run", "data/bend.scene", "--set", kv, "--out", "/nonexistent/never")
    k, v = kv.split("=")
    sc = lcebeam.load("bend")
    before = sc.text
    with pytest.raises(lcebeam.InputError) as e:
        sc.set(**{k: v})
    assert str(e.value) == want
    assert e.value.code == _lib.EPARSE
    assert sc.text == before      # nothing half set


def test_missing_file_and_bad_scene_are_the_cli_messages(tmp_path):
    want = cli_message("run", "data/nope.scene")
    with pytest.raises(lcebeam.InputError) as e:
        lcebeam.load("data/nope.scene")
    assert str(e.value) == want
    with pytest.raises(lcebeam.InputError, match="no shipped scene|cannot open"):
        lcebeam.load("nope")
    bad = tmp_path / "bad.scene"
    bad.write_text("J = 400\nlit_from = 0.9\nlit_to = 0.2\n")
    want = cli_message("run", str(bad))
    with pytest.raises(lcebeam.InputError) as e:
        lcebeam.load(str(bad)).run()
    assert str(e.value) == want


def test_history_is_the_cli_history_bit_for_bit(tmp_path):
    for scene, sets in [("bend", {"J": 800}), ("oscill", {"t_end": 0.3})]:
        args = [x for k, v in sets.items() for x in ("--set", "%s=%s" % (k, v))]
        cli("run", "data/%s.scene" % scene, *args, "--out", str(tmp_path / scene))
        names, rows = read_tsv(tmp_path / scene / "history.tsv")
        r = lcebeam.load(scene).set(**sets).run()
        assert list(r.history) == names
        for j, n in enumerate(names):
            assert r.history[n].dtype == np.float64
            same_bits(r.history[n], rows[:, j])
        assert r.status == "complete" and r.error is None
        with open(tmp_path / scene / "summary.tsv") as f:
            summ = dict(line.rstrip("\n").split("\t", 1) for line in f)
        for k in ("steps", "rejected_steps", "newton_iters", "rod_method", "t_reached", "status"):
            assert str(r.summary[k]) == summ[k] or float(r.summary[k]) == float(summ[k])
        assert r.stats["steps"] == r.summary["steps"]


def test_run_pieces_callbacks_twice_and_folder(tmp_path):
    sc = lcebeam.load("bend")
    whole = sc.run().history
    rows = []
    with lcebeam.Run(sc, on_row=rows.append, progress=lambda *a: None) as r:
        r.advance(3.0)
        assert r.time == 3.0
        assert r.history["t"][-1] == 3.0
        r.solve()
        for n in whole:
            same_bits(r.history[n], whole[n])
        assert len(rows) == len(whole["t"]) and rows[-1]["t"] == 30.0
        with pytest.raises(lcebeam.Error) as e:
            r.solve()                    # asked twice
        assert e.value.code == _lib.ESTATE and "the run has ended" in str(e.value)
    # a callback that says stop: the run ends after a whole step
    got = []
    res = sc.run(on_row=lambda row: got.append(row) or len(got) == 4)
    assert res.status == "interrupted" and len(res.history["t"]) == 4
    # an exception in a callback stops the run and is raised
    with pytest.raises(ZeroDivisionError):
        sc.run(on_row=lambda row: 1 / 0)
    # the run folder
    res = sc.run(out=tmp_path / "f")
    names, rows2 = read_tsv(tmp_path / "f" / "history.tsv")
    same_bits(rows2[:, names.index("tip_y")], res.history["tip_y"])
    with pytest.raises(lcebeam.Error) as e:
        sc.run(out=tmp_path / "f")      # a complete run there, no force
    assert e.value.code == _lib.EEXIST
    sc.run(out=tmp_path / "f", force=True)
    # settings on a copy
    assert sc.run(t_end=1).history["t"][-1] == 1.0 and sc["t_end"] == 30


def test_null_handles():
    lib = _lib.lib
    buf = ctypes.create_string_buffer(64)
    assert lib.lcebeam_run_solve(None) == _lib.EARG
    assert lib.lcebeam_scene_set(None, b"J", b"1") == _lib.EARG
    assert lib.lcebeam_scene_get(None, b"J", buf, 64) == _lib.EARG
    assert lib.lcebeam_run_new(None, ctypes.byref(ctypes.c_void_p()), buf, 64) == _lib.EARG
    assert lib.lcebeam_stability_new(None, ctypes.byref(ctypes.c_void_p()), buf, 64) == _lib.EARG
    assert lib.lcebeam_stability_nmodes(None) == 0


def test_stability_and_find_are_the_clis(tmp_path):
    cli("stability", "data/oscill_sustained.scene", "--out", str(tmp_path / "s"))
    names, rows = read_tsv(tmp_path / "s" / "stability.tsv")
    st = lcebeam.load("oscill_sustained").stability()
    assert len(st.modes) == len(rows)
    same_bits([m["sigma"] for m in st.modes], rows[:, names.index("sigma")])
    same_bits([m["freq_Hz"] for m in st.modes], rows[:, names.index("freq")])
    assert st.eigenvalues[0].real == st.leading["sigma"] and not st.stable
    assert st.steady["steady_method"] == "newton" and len(st.rod_omega) > 2
    cli("stability", "data/oscill_sustained.scene", "--find", "J=10:1e5", "--out", str(tmp_path / "f"))
    with open(tmp_path / "f" / "summary.tsv") as f:
        summ = dict(line.rstrip("\n").split("\t", 1) for line in f)
    fi = lcebeam.load("oscill_sustained").stability(find=("J", 10, 1e5))
    # summary.tsv prints the value to the digits its error supports; _fine whole
    c0 = fi.crossings[0]
    assert c0["fine"] == float(summ["critical_J_fine"]) and c0["freq_fine"] == float(summ["critical_freq_Hz_fine"])
    assert abs(fi.critical - float(summ["critical_J"])) <= c0["err"] < 1e-3 * fi.critical
    assert abs(fi.freq_Hz - float(summ["critical_freq_Hz"])) <= c0["freq_err"]
    assert fi.crossings[0]["direction"] == 1 and fi.crossings[0]["refined"] == 1
    assert fi.path["value"][0] == 10 and fi.skipped == 0
    # bad input: the program's messages
    want = cli_message("stability", "data/bend.scene", "--out", "/nonexistent/never")
    with pytest.raises(lcebeam.InputError) as e:
        lcebeam.load("bend").stability()
    assert str(e.value) == want
    want = cli_message("stability", "data/oscill_sustained.scene", "--find", "n_s=8:16")
    with pytest.raises(lcebeam.InputError) as e:
        lcebeam.load("oscill_sustained").stability(find=("n_s", 8, 16))
    assert str(e.value) == want
    with pytest.raises(lcebeam.InputError, match="needs LO < HI"):
        lcebeam.load("oscill_sustained").stability(find=("J", 3, 1))


def _osc(t_end=0.3):
    return lcebeam.load("oscill").set(t_end=t_end).run().history


def test_two_runs_in_two_threads_are_the_serial_bits():
    serial = [_osc(), lcebeam.load("bend").run().history]
    with concurrent.futures.ThreadPoolExecutor(2) as ex:
        par = list(ex.map(lambda f: f(), [_osc, lambda: lcebeam.load("bend").run().history]))
    for s, p in zip(serial, par):
        for n in s:
            same_bits(s[n], p[n])


def test_the_solve_releases_the_gil():
    """While a run solves in a thread, this thread runs Python: with the GIL held for the
    whole foreign call it would get (almost) no turn until the call returned."""
    done = threading.Event()
    t = threading.Thread(target=lambda: (_osc(1.0), done.set()))
    t0 = time.perf_counter()
    t.start()
    turns = 0
    while not done.is_set():
        turns += 1
        time.sleep(0.001)
    t.join()
    wall = time.perf_counter() - t0
    assert wall > 0.05
    assert turns > 0.25 * wall / 0.001 * 0.1, (turns, wall)   # >= 2.5 % of the 1 ms turns it could get


def test_ctrl_c_stops_after_a_whole_step_and_leaks_nothing():
    """In a child Python (pytest owns this one's SIGINT): SIGINT 0.3 s into a ~5 s run."""
    code = r"""
import os, signal, threading, time, gc, lcebeam
# Python's own Ctrl-C handler even where this process was started with SIGINT ignored
# (a background job of a shell without job control inherits SIG_IGN, and Python then
# leaves it so): the test is of the package's answer to KeyboardInterrupt
signal.signal(signal.SIGINT, signal.default_int_handler)
sc = lcebeam.load("oscill")          # t_end = 10 s: several seconds of solving
base = lcebeam.live_blocks()
threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
t0 = time.perf_counter()
try:
    sc.run()
    print("not interrupted")
except KeyboardInterrupt:
    dt = time.perf_counter() - t0
    gc.collect()
    print("interrupted %.3f %d" % (dt, lcebeam.live_blocks() - base))
r = sc.run(t_end=0.05)                 # the library still works
print("after", r.status)
"""
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "python"))
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    out = p.stdout.split()
    assert p.returncode == 0, p.stderr
    assert out[0] == "interrupted", p.stdout
    assert float(out[1]) < 2.0          # stopped at the next step, not at t_end
    assert int(out[2]) == 0             # nothing leaked
    assert out[3:] == ["after", "complete"]


def _fit_data():
    """bend to t = 3 s, tip_y and T_max every 0.2 s, each offset by a fixed +-sigma (no
    random numbers), the sigmas given: a dict of NumPy columns."""
    h = lcebeam.load("bend").set(t_end=3, dt_shape=0, dt_out=0.2).run().history
    i = np.arange(len(h["t"]))
    return {"t": h["t"], "tip_y": h["tip_y"] + np.where(i % 2, 2e-7, -2e-7), "sigma_tip_y": np.full(len(i), 2e-7),
            "T_max": h["T_max"] + np.where(i % 3, 0.02, -0.02), "sigma_T_max": np.full(len(i), 0.02)}


FIT_SET = ["--set", "t_end=3", "--set", "dt_shape=0", "--set", "zeta=150000"]


def test_fit_is_the_clis_fit(tmp_path):
    data = _fit_data()
    path = tmp_path / "data.tsv"
    path.write_text(lcebeam._table_text(data))
    cli("fit", "data/bend.scene", *FIT_SET, "--data", str(path), "--fit", "zeta,C_th", "--out", str(tmp_path / "f"))
    with open(tmp_path / "f" / "fit.tsv") as f:
        head = f.readline()[2:].rstrip("\n").split("\t")
        rows = [line.rstrip("\n").split("\t") for line in f if not line.startswith("#")]
    scene = lcebeam.load("bend").set(t_end=3, dt_shape=0, zeta=150000)
    for r in (lcebeam.fit(scene, data, fit=("zeta", "C_th")), scene.fit(str(path), fit="zeta,C_th", jobs=2)):
        assert r.keys == [row[0] for row in rows] == ["zeta", "C_th"]
        col = {n: np.array([float(row[head.index(n)]) for row in rows]) for n in ("start", "value", "stderr", "lo95", "hi95")}
        same_bits(r.start, col["start"])
        same_bits(r.values, col["value"])
        same_bits(r.stderr, col["stderr"])
        same_bits(r.interval[:, 0], col["lo95"])
        same_bits(r.interval[:, 1], col["hi95"])
        with open(tmp_path / "f" / "fit_corr.tsv") as f:
            corr = [[float(x) for x in line.split("\t")[1:]] for line in f if not line.startswith("#")]
        same_bits(r.corr, corr)
        names, hist = read_tsv(tmp_path / "f" / "fit_history.tsv")
        assert list(r.history) == names == ["t", "tip_y", "tip_y_model", "tip_y_resid", "tip_y_sigma",
                                            "T_max", "T_max_model", "T_max_resid", "T_max_sigma"]
        for j, n in enumerate(names):
            same_bits(r.history[n], hist[:, j])
        with open(tmp_path / "f" / "summary.tsv") as f:
            summ = dict(line.rstrip("\n").split("\t", 1) for line in f)
        assert r.chi2 == float(summ["fit_chi2"]) and r.dof == int(summ["fit_dof"]) == r.nobs - 2
        assert r.runs == int(summ["fit_runs"]) and r.status == summ["fit_status"] == "converged"
        assert summ["warnings"] == (" | ".join(r.warnings) if r.warnings else "none")
        # the truth (zeta 1.25e5, C_th 3e-4) inside the intervals, the start (1.5e5) not
        assert r.interval[0, 0] < 1.25e5 < r.interval[0, 1] < 1.5e5
        assert r.interval[1, 0] < 3e-4 < r.interval[1, 1]
        assert r.corr.shape == (2, 2) and r.corr[0, 0] == 1.0


def test_fit_bad_input_is_the_cli_message(tmp_path):
    data = _fit_data()
    scene = lcebeam.load("bend").set(t_end=3, dt_shape=0, zeta=150000)
    path = tmp_path / "data.tsv"
    path.write_text(lcebeam._table_text(data))
    for keys in ("bc", "n_s", "zeta,zeta", "zetta"):
        want = cli_message("fit", "data/bend.scene", *FIT_SET, "--data", str(path), "--fit", keys)
        with pytest.raises(lcebeam.InputError) as e:
            scene.fit(data, fit=keys.split(","))
        assert str(e.value) == want
    bad = tmp_path / "bad.tsv"
    bad.write_text("# t tip_q\n0 1\n1 2\n2 3\n")
    want = cli_message("fit", "data/bend.scene", *FIT_SET, "--data", str(bad), "--fit", "zeta")
    with pytest.raises(lcebeam.InputError) as e:
        scene.fit(str(bad), fit=["zeta"])
    assert str(e.value) == want and "tip_q" in want
    with pytest.raises(lcebeam.InputError, match="^data:.*tip_q"):
        scene.fit({"t": [0.0, 1.0, 2.0], "tip_q": [1.0, 2.0, 3.0]}, fit=["zeta"])
    with pytest.raises(lcebeam.InputError, match="no column 't'"):
        scene.fit({"tip_y": [0.0]}, fit=["zeta"])
    with pytest.raises(lcebeam.InputError, match="has 2 values"):
        scene.fit({"t": [0.0, 1.0, 2.0], "tip_y": [1.0, 2.0]}, fit=["zeta"])
