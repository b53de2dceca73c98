"""lcebeam: photo-actuated liquid-crystal-elastomer beams under light, from Python.

    import lcebeam
    scene = lcebeam.load("bend")            # a shipped scene, or a path: "data/bend.scene"
    scene.set(J=800)                          # as --set J=800: same checks, same messages
    result = scene.run()                      # the solve runs without the GIL
    result.history["tip_y"]                   # NumPy float64 columns by name
    result.summary["steps"], result.warnings
    lcebeam.load("oscill_sustained").stability(find=("J", 10, 1e5)).critical
    lcebeam.fit(scene, "measured.tsv", fit=("zeta", "C_th")).values   # lcebeam fit

Over the shared library liblcebeam (include/lcebeam.h; docs/python.md).  Every result is
a copy in Python objects: nothing is left in the library after a call returns.  Bad
input raises lcebeam.InputError (a ValueError) with the command line's message; a solver
failure lcebeam.SolverError; Ctrl-C during a run stops it after a whole step, frees it,
and raises KeyboardInterrupt.
"""
import ctypes
import math
import os
import threading

import numpy as np

from . import _lib
from ._lib import lib

__all__ = ["load", "load_string", "Scene", "Run", "Result", "Stability", "Find", "fit", "Fit", "keys", "scenes",
           "version", "live_blocks", "Error", "InputError", "SolverError"]


class Error(RuntimeError):
    """A failure of the library: .code (lcebeam.h's LCEBEAM_E*), the message as args[0]."""

    def __init__(self, message, code):
        super().__init__(message)
        self.code = code


class InputError(Error, ValueError):
    """Bad input: a key, a value, a file, a scene the analysis does not apply to."""


class SolverError(Error):
    """The solver failed (step rejected down to dt_min, no steady state, ...)."""


def _raise(code, message):
    message = message.decode() if isinstance(message, bytes) else message
    if code in (_lib.EPARSE, _lib.EARG):
        raise InputError(message, code)
    if code == _lib.ENOMEM:
        raise MemoryError(message)
    if code in (_lib.EIO, _lib.EBUSY, _lib.EEXIST, _lib.ESTATE):
        raise Error(message, code)
    raise SolverError(message, code)


def _b(s):
    return s.encode() if isinstance(s, str) else s


def _s(b):
    return b.decode() if b is not None else None


def live_blocks():
    """Blocks the library holds now, over every handle (0 when all are freed: a leak check)."""
    return lib.lcebeam_live_blocks()


def version():
    """The library's version ("0.3.0")."""
    return _s(lib.lcebeam_version())


def scenes():
    """The names of the shipped scenes ("bend", ...)."""
    return [_s(lib.lcebeam_scene_builtin_name(i)) for i in range(lib.lcebeam_nscenes())]


def keys():
    """Every scene key as `lcebeam keys` lists it: a dict name -> dict(unit, default, lo, hi,
    lo_open, kind ("real", "int", "word"), words, group, doc)."""
    out = {}
    k = _lib.Key()
    for i in range(lib.lcebeam_nkeys()):
        lib.lcebeam_key_info(i, ctypes.byref(k))
        kind = ("real", "int", "word")[k.kind]
        words = []
        if kind == "word":
            j = 0
            while k.words[j]:
                words.append(_s(k.words[j]))
                j += 1
        default = _s(k.def_word) if kind == "word" else (int(k.def_) if kind == "int" else k.def_)
        out[_s(k.name)] = dict(unit=_s(k.unit), default=default, lo=k.lo, hi=k.hi, lo_open=bool(k.lo_open),
                               kind=kind, words=words, group=_s(k.group), doc=_s(k.doc))
    return out


def _fmt(v):
    if isinstance(v, bool):
        return "on" if v else "off"
    if isinstance(v, (float, np.floating)):
        return repr(float(v))   # the shortest text that reads back to the same double
    return str(v)


class Scene:
    """Every parameter of a run (a handle of the library; copied into each run)."""

    def __init__(self, _h=None):
        if _h is None:
            h = ctypes.c_void_p()
            err = _lib.errbuf()
            rc = lib.lcebeam_scene_new(ctypes.byref(h), err, len(err))
            if rc:
                _raise(rc, err.value)
            _h = h
        self._h = _h

    def __del__(self, _free=lib.lcebeam_scene_free):   # bound now: at exit the module's globals may be gone
        h, self._h = getattr(self, "_h", None), None
        if h:
            _free(h)

    def copy(self):
        h = ctypes.c_void_p()
        rc = lib.lcebeam_scene_copy(self._h, ctypes.byref(h))
        if rc:
            _raise(rc, "copy failed")
        return Scene(h)

    @property
    def name(self):
        return _s(lib.lcebeam_scene_name(self._h))

    def set(self, **kv):
        """Set keys as --set does (numbers, True/False for on/off, or words); returns self.
        A bad key or value raises InputError with the command line's message; keys set
        before it in the same call stay set."""
        for k, v in kv.items():
            rc = lib.lcebeam_scene_set(self._h, _b(k), _b(_fmt(v)))
            if rc:
                _raise(rc, lib.lcebeam_scene_errmsg(self._h))
        return self

    def get(self, key):
        """The value of key: a float, an int, or the word."""
        buf = ctypes.create_string_buffer(128)
        if lib.lcebeam_scene_get(self._h, _b(key), buf, len(buf)):
            raise KeyError(key)
        text = _s(buf.value)
        kind = keys_kind().get(key)
        return float(text) if kind == "real" else int(text) if kind == "int" else text

    __getitem__ = get

    def __setitem__(self, key, value):
        self.set(**{key: value})

    def validate(self):
        """The cross-key checks a run makes; raises InputError."""
        rc = lib.lcebeam_scene_validate(self._h)
        if rc:
            _raise(rc, lib.lcebeam_scene_errmsg(self._h))
        return self

    @property
    def warnings(self):
        """Warnings on the settings as they are (a value that looks like another unit, ...)."""
        n = lib.lcebeam_scene_nwarnings(self._h)
        return [_s(lib.lcebeam_scene_warning(self._h, i)) for i in range(n)]

    @property
    def text(self):
        """The whole scene as a scene file (what `lcebeam params` prints)."""
        n = lib.lcebeam_scene_write(self._h, None, 0)
        buf = ctypes.create_string_buffer(n + 1)
        lib.lcebeam_scene_write(self._h, buf, len(buf))
        return _s(buf.value)

    def __repr__(self):
        return "<lcebeam.Scene %s>" % self.name

    def run(self, out=None, force=False, on_row=None, progress=None, **settings):
        """Run to t_end: a Result.  settings are set on a copy first (scene.run(t_end=3));
        out: also write the usual run folder there (force: replace a complete run);
        on_row(row: dict) with each history row as made (return True to stop the run:
        Result.status is then "interrupted"); progress(t, t_end, steps, wall_s)."""
        sc = self.copy().set(**settings) if settings else self
        with Run(sc, out=out, force=force, on_row=on_row, progress=progress) as r:
            r.solve()
            return r.result()

    def stability(self, find=None, all=False, points=0):
        """The linear stability of the steady lit equilibrium (`lcebeam stability`): a
        Stability; with find=(key, lo, hi) the value of key where the leading pair crosses
        sigma = 0 (--find; all=True: every crossing; points: grid samples): a Find."""
        if find is not None:
            key, lo, hi = find
            return Find(self, key, lo, hi, all, points)
        return Stability(self)

    def fit(self, data, fit=("zeta", "C_th"), jobs=1, max_runs=None):
        """`lcebeam fit`: the keys `fit` calibrated against data (lcebeam.fit): a Fit."""
        return Fit(self, data, fit, jobs, max_runs)


_KINDS = None


def keys_kind():
    global _KINDS   # read-only after the first call: the key table does not change
    if _KINDS is None:
        _KINDS = {k: v["kind"] for k, v in keys().items()}
    return _KINDS


def load(scene):
    """A scene: a path to a scene file, or the name of a shipped scene ("bend")."""
    h = ctypes.c_void_p()
    err = _lib.errbuf()
    if not os.path.exists(scene) and scene in scenes():
        rc = lib.lcebeam_scene_load_builtin(_b(scene), ctypes.byref(h), err, len(err))
    else:
        rc = lib.lcebeam_scene_load(_b(os.fspath(scene)), ctypes.byref(h), err, len(err))
    if rc:
        _raise(rc, err.value)
    return Scene(h)


def load_string(text, name="scene"):
    """A scene from the text of a scene file (messages name it `name`)."""
    h = ctypes.c_void_p()
    err = _lib.errbuf()
    t = _b(text)
    rc = lib.lcebeam_scene_load_string(_b(name), t, len(t), ctypes.byref(h), err, len(err))
    if rc:
        _raise(rc, err.value)
    return Scene(h)


def _parse(v):
    try:
        x = float(v)
        return int(v) if v.lstrip("-").isdigit() else x
    except ValueError:
        return v


class Result:
    """A finished run: history (dict of NumPy float64 columns, history.tsv's order),
    summary (dict: summary.tsv's solver lines, numbers as numbers), warnings (list),
    stats (dict), status ("complete", "interrupted", ...), error (message or None)."""

    def __init__(self, history, summary, warnings, stats, status, error):
        self.history, self.summary, self.warnings = history, summary, warnings
        self.stats, self.status, self.error = stats, status, error

    def __repr__(self):
        n = len(next(iter(self.history.values()))) if self.history else 0
        return "<lcebeam.Result %s, %d rows, %d warnings>" % (self.status, n, len(self.warnings))


class Run:
    """A run in steps: Run(scene).advance(t) ... .solve(); .history at any point; .cancel()
    from another thread; a context manager (close() frees it).  Scene.run() is this."""

    def __init__(self, scene, out=None, force=False, on_row=None, progress=None):
        h = ctypes.c_void_p()
        err = _lib.errbuf()
        rc = lib.lcebeam_run_new(scene._h, ctypes.byref(h), err, len(err))
        if rc:
            _raise(rc, err.value)
        self._h = h
        self._exc = None
        self._cols = [_s(lib.lcebeam_run_column_name(h, j)) for j in range(lib.lcebeam_run_ncols(h))]
        self._cbs = []
        if on_row is not None:
            def row(ctx, v, n):
                try:
                    return 1 if on_row(dict(zip(self._cols, v[:n]))) else 0
                except BaseException as e:   # stop the run, raise it after
                    self._exc = e
                    return 1
            cb = _lib.ROW_FN(row)
            self._cbs.append(cb)
            lib.lcebeam_run_set_row_fn(h, cb, None)
        if progress is not None:
            cb = _lib.PROGRESS_FN(lambda ctx, t, te, steps, wall: progress(t, te, steps, wall))
            self._cbs.append(cb)
            lib.lcebeam_run_set_progress_fn(h, cb, None)
        if out is not None:
            rc = lib.lcebeam_run_set_output(h, _b(os.fspath(out)), 1 if force else 0)
            if rc:
                msg = lib.lcebeam_run_errmsg(h)
                self.close()
                _raise(rc, msg)

    def close(self, _free=lib.lcebeam_run_free):
        """Free the run (its history is gone; a Result holds copies).  Again: nothing."""
        h, self._h = getattr(self, "_h", None), None
        if h:
            _free(h)

    def __del__(self):
        self.close()

    def __enter__(self):
        return self

    def __exit__(self, *a):
        self.close()

    def cancel(self):
        if self._h:
            lib.lcebeam_run_cancel(self._h)

    def _call(self, t):
        """lcebeam_run_advance without the GIL; from the main thread in a worker thread,
        so that Ctrl-C (KeyboardInterrupt in the main thread) cancels it at a whole step.
        The worker's end is a flag it sets (not Thread.join, which a KeyboardInterrupt can
        leave returning early): the run is freed only after the worker has left it."""
        if threading.current_thread() is not threading.main_thread():
            return lib.lcebeam_run_advance(self._h, t)
        box, done, h = [], threading.Event(), self._h

        def work():
            try:
                box.append(lib.lcebeam_run_advance(h, t))
            finally:
                done.set()
        threading.Thread(target=work, daemon=True).start()
        try:
            while not done.is_set():
                done.wait(0.05)
        except KeyboardInterrupt:
            lib.lcebeam_run_cancel(h)
            while not done.is_set():      # a second Ctrl-C must not free the run under the worker
                try:
                    done.wait(0.05)
                except KeyboardInterrupt:
                    pass
            self.close()
            raise
        return box[0]

    def advance(self, t):
        """Step to the first accepted state at or beyond t [s] (or t_end)."""
        rc = self._call(float(t))
        if self._exc is not None:
            e, self._exc = self._exc, None
            raise e
        if rc and rc != _lib.EINTR:
            _raise(rc, lib.lcebeam_run_errmsg(self._h))
        return self

    def solve(self):
        return self.advance(math.inf)

    @property
    def time(self):
        return lib.lcebeam_run_time(self._h)

    @property
    def history(self):
        n = lib.lcebeam_run_nrows(self._h)
        out = {}
        got = ctypes.c_long()
        for c in self._cols:
            a = np.empty(n, dtype=np.float64)
            lib.lcebeam_run_copy_column(self._h, _b(c), a.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), n,
                                        ctypes.byref(got))
            out[c] = a
        return out

    @property
    def summary(self):
        n = lib.lcebeam_run_summary(self._h, None, 0)
        buf = ctypes.create_string_buffer(n + 1)
        lib.lcebeam_run_summary(self._h, buf, len(buf))
        out = {}
        for line in _s(buf.value).splitlines():
            k, _, v = line.partition("\t")
            out[k] = _parse(v)
        return out

    @property
    def warnings(self):
        return [_s(lib.lcebeam_run_warning(self._h, i)) for i in range(lib.lcebeam_run_nwarnings(self._h))]

    @property
    def stats(self):
        st = _lib.Stats()
        lib.lcebeam_run_get_stats(self._h, ctypes.byref(st))
        return {f: getattr(st, f) for f, _ in _lib.Stats._fields_}

    def result(self):
        rc = lib.lcebeam_run_status(self._h)
        status = "complete" if rc == 0 and lib.lcebeam_run_done(self._h) else \
            "interrupted" if rc == _lib.EINTR else "running" if rc == 0 else _s(lib.lcebeam_strerror(rc))
        err = _s(lib.lcebeam_run_errmsg(self._h)) or None
        return Result(self.history, self.summary, self.warnings, self.stats, status, err)


class Stability:
    """`lcebeam stability SCENE`: modes (list of dicts, the leading first: sigma [1/s],
    omega [rad/s], freq_Hz, rod_mode, share_rod, share_photo, share_heat), eigenvalues
    (NumPy complex, sigma + i omega), steady (dict: method, tip_x, tip_y, ...), rod_omega."""

    def __init__(self, scene):
        h = ctypes.c_void_p()
        err = _lib.errbuf()
        rc = lib.lcebeam_stability_new(scene._h, ctypes.byref(h), err, len(err))
        if rc:
            _raise(rc, err.value)
        try:
            m = _lib.Mode()
            self.modes = []
            for i in range(lib.lcebeam_stability_nmodes(h)):
                lib.lcebeam_stability_mode(h, i, ctypes.byref(m))
                self.modes.append({f: getattr(m, f) for f, _ in _lib.Mode._fields_})
            s = _lib.Steady()
            lib.lcebeam_stability_steady(h, ctypes.byref(s))
            self.steady = {f: getattr(s, f) for f, _ in _lib.Steady._fields_}
            self.steady["steady_method"] = _s(s.steady_method)
            n = ctypes.c_int()
            w = lib.lcebeam_stability_rod_omega(h, ctypes.byref(n))
            self.rod_omega = np.array(w[:n.value], dtype=np.float64)
        finally:
            lib.lcebeam_stability_free(h)
        self.eigenvalues = np.array([complex(m["sigma"], m["omega"]) for m in self.modes])
        self.leading = self.modes[0] if self.modes else None
        self.stable = bool(self.leading and self.leading["sigma"] < 0)

    def __repr__(self):
        return "<lcebeam.Stability leading %r, %s>" % (self.eigenvalues[0] if len(self.eigenvalues) else None,
                                                      "stable" if self.stable else "unstable")


class Find:
    """--find: crossings (list of dicts: value, freq_Hz, width, refined, direction; err,
    freq_err the error of value and freq_Hz; fine, coarse, freq_fine, freq_coarse, n_s,
    n_s_coarse the two solves they are extrapolated from),
    critical / freq_Hz (the first crossing's, or None), path (dict of NumPy arrays: value,
    ok, sigma, freq_Hz, tip_x, tip_y), skipped and note."""

    def __init__(self, scene, key, lo, hi, all=False, points=0):
        h = ctypes.c_void_p()
        err = _lib.errbuf()
        rc = lib.lcebeam_find_new(scene._h, _b(key), float(lo), float(hi), 1 if all else 0, int(points),
                                  ctypes.byref(h), err, len(err))
        if rc:
            _raise(rc, err.value)
        try:
            c = _lib.Crossing()
            self.crossings = []
            for i in range(lib.lcebeam_find_ncrossings(h)):
                lib.lcebeam_find_crossing(h, i, ctypes.byref(c))
                self.crossings.append({f: getattr(c, f) for f, _ in _lib.Crossing._fields_})
            p = _lib.PathPoint()
            rows = []
            for i in range(lib.lcebeam_find_npath(h)):
                lib.lcebeam_find_path(h, i, ctypes.byref(p))
                rows.append([getattr(p, f) for f, _ in _lib.PathPoint._fields_])
            a = np.array(rows, dtype=np.float64).reshape(-1, len(_lib.PathPoint._fields_))
            self.path = {f: a[:, j] for j, (f, _) in enumerate(_lib.PathPoint._fields_)}
            self.skipped = lib.lcebeam_find_nskipped(h)
            self.note = _s(lib.lcebeam_find_note(h))
        finally:
            lib.lcebeam_find_free(h)
        self.key = key
        self.critical = self.crossings[0]["value"] if self.crossings else None
        self.freq_Hz = self.crossings[0]["freq_Hz"] if self.crossings else None

    def __repr__(self):
        return "<lcebeam.Find %s: %d crossings %s>" % (self.key, len(self.crossings),
                                                     [c["value"] for c in self.crossings])


def _table_text(data):
    """The text of a data table (docs/fit.md) from a dict of columns with "t": the
    header "# t COL ...", then one row per time, each value written to round-trip
    (repr of the double), NaN as "nan" (a missing value)."""
    if "t" not in data:
        raise InputError("data: no column 't' (a dict of NumPy columns with the times as 't')", _lib.EPARSE)
    names = ["t"] + [k for k in data if k != "t"]
    cols = [np.asarray(data[k], dtype=np.float64).ravel() for k in names]
    n = len(cols[0])
    for k, c in zip(names, cols):
        if len(c) != n:
            raise InputError("data: column '%s' has %d values, 't' has %d" % (k, len(c), n), _lib.EPARSE)
    lines = ["# " + " ".join(names)]
    for i in range(n):
        lines.append(" ".join(repr(float(c[i])) for c in cols))
    return "\n".join(lines) + "\n"


class Fit:
    """`lcebeam fit SCENE --data DATA --fit KEYS` (docs/fit.md), in memory: keys (names, in
    the order given), values, stderr (inf: not determined), interval (K x 2: the
    95 % interval), start, units, log_scale, at_bound (NumPy), corr (K x K, NumPy), chi2,
    dof, nobs, runs, iters, status ("converged", "degenerate", "at_bound", "budget",
    "stalled"), warnings (list), history (fit_history.tsv's columns: t, COL, COL_model,
    COL_resid, COL_sigma; NumPy).  The same numbers as the command line's files, bit for
    bit."""

    def __init__(self, scene, data, fit=("zeta", "C_th"), jobs=1, max_runs=None):
        if isinstance(data, dict):
            text, is_path = _table_text(data), 0
        else:
            text, is_path = os.fspath(data), 1
        keys = fit if isinstance(fit, str) else ",".join(fit)
        h = ctypes.c_void_p()
        err = _lib.errbuf()
        rc = lib.lcebeam_fit_new(scene._h, _b(text), is_path, _b(keys), int(jobs), int(max_runs or 0),
                                 ctypes.byref(h), err, len(err))
        if rc:
            _raise(rc, err.value)
        try:
            k = _lib.FitKey()
            rows = []
            for i in range(lib.lcebeam_fit_nkeys(h)):
                lib.lcebeam_fit_param(h, i, ctypes.byref(k))
                rows.append((_s(k.name), _s(k.unit), k.log_scale, k.start, k.value, k.se, k.lo95, k.hi95, k.at_bound))
            K = len(rows)
            self.keys = [r[0] for r in rows]
            self.units = [r[1] for r in rows]
            self.log_scale = np.array([bool(r[2]) for r in rows])
            self.start = np.array([r[3] for r in rows], dtype=np.float64)
            self.values = np.array([r[4] for r in rows], dtype=np.float64)
            self.stderr = np.array([r[5] for r in rows], dtype=np.float64)
            self.interval = np.array([[r[6], r[7]] for r in rows], dtype=np.float64).reshape(K, 2)
            self.at_bound = np.array([bool(r[8]) for r in rows])
            n = ctypes.c_int()
            c = lib.lcebeam_fit_corr(h, ctypes.byref(n))
            self.corr = np.array(c[:n.value * n.value], dtype=np.float64).reshape(n.value, n.value)
            self.chi2 = lib.lcebeam_fit_chi2(h)
            self.dof = lib.lcebeam_fit_dof(h)
            self.nobs = lib.lcebeam_fit_nobs(h)
            self.runs = lib.lcebeam_fit_runs(h)
            self.iters = lib.lcebeam_fit_iters(h)
            self.status = _s(lib.lcebeam_fit_status(h))
            self.warnings = [_s(lib.lcebeam_fit_warning(h, i)) for i in range(lib.lcebeam_fit_nwarnings(h))]
            self.history = {}
            nr = ctypes.c_long()
            for j in range(lib.lcebeam_fit_ncols(h)):
                name = lib.lcebeam_fit_column_name(h, j)
                col = lib.lcebeam_fit_column(h, name, ctypes.byref(nr))
                self.history[_s(name)] = np.array(col[:nr.value], dtype=np.float64)
        finally:
            lib.lcebeam_fit_free(h)

    def __repr__(self):
        return "<lcebeam.Fit %s: %s>" % (self.status, ", ".join(
            "%s = %.6g +- %.3g" % (k, v, e) for k, v, e in zip(self.keys, self.values, self.stderr)))


def fit(scene, data, fit=("zeta", "C_th"), jobs=1, max_runs=None):
    """Calibrate scene keys against a measured history, as `lcebeam fit` (docs/fit.md).

    scene: a Scene (or a path / shipped name for load); data: the path of a table
    ("# t COL ...", history.tsv's columns, optional sigma_COL), or a dict of NumPy columns
    with "t" (the table is built from it); fit: the keys (a sequence, or "KEY,KEY");
    jobs: threads for a Jacobian's runs; max_runs: the run budget (None: 120).  A Fit.
    Bad data or keys raise InputError with the command line's message."""
    if not isinstance(scene, Scene):
        scene = load(scene)
    return Fit(scene, data, fit, jobs, max_runs)
