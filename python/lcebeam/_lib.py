"""The shared library and the prototypes of include/lcebeam.h (ctypes: every foreign call
releases the GIL for its duration)."""
import ctypes
import ctypes.util
import os

from ctypes import (CFUNCTYPE, POINTER, Structure, c_char_p, c_double, c_int, c_long,
                    c_size_t, c_void_p)

MAJOR = 0

OK, ENOMEM, EPARSE, ENEWTON, ENAN, ELAPACK, ESPLIT, EIO, EINTR, EDTMIN, EARG, EBUSY, EEXIST, ESTATE = (
    0, -1, -2, -3, -4, -5, -6, -7, -8, -9, -10, -11, -12, -13)


def _find():
    """$LCEBEAM_LIB, else the copy inside the package (make python), else the system's."""
    env = os.environ.get("LCEBEAM_LIB")
    if env:
        return env
    here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "liblcebeam.so.%d" % MAJOR)
    if os.path.exists(here):
        return here
    return ctypes.util.find_library("lcebeam") or "liblcebeam.so.%d" % MAJOR


lib = ctypes.CDLL(_find())


class Key(Structure):
    _fields_ = [("name", c_char_p), ("unit", c_char_p), ("doc", c_char_p), ("group", c_char_p),
                ("kind", c_int), ("words", POINTER(c_char_p)), ("def_", c_double),
                ("def_word", c_char_p), ("lo", c_double), ("hi", c_double), ("lo_open", c_int)]


class Stats(Structure):
    _fields_ = [("steps", c_long), ("rejected_steps", c_long), ("rejected_error", c_long),
                ("rejected_solver", c_long), ("split_iters", c_long), ("newton_iters", c_long),
                ("rod_calls", c_long), ("split_iters_max", c_int), ("dt_min_used", c_double),
                ("dt_max_used", c_double), ("wall_s", c_double), ("wall_photo_s", c_double),
                ("wall_heat_s", c_double), ("wall_rod_s", c_double), ("wall_output_s", c_double)]


class Mode(Structure):
    _fields_ = [("sigma", c_double), ("omega", c_double), ("freq_Hz", c_double), ("rod_mode", c_int),
                ("share_rod", c_double), ("share_photo", c_double), ("share_heat", c_double)]


class Steady(Structure):
    _fields_ = [("steady_method", c_char_p), ("steady_iters", c_int), ("steady_residual", c_double),
                ("tip_x", c_double), ("tip_y", c_double), ("tip_theta", c_double), ("n_full", c_int),
                ("n_reduced", c_int)]


class Crossing(Structure):
    _fields_ = [("value", c_double), ("freq_Hz", c_double), ("width", c_double), ("refined", c_int),
                ("direction", c_int), ("err", c_double), ("freq_err", c_double), ("fine", c_double),
                ("coarse", c_double), ("freq_fine", c_double), ("freq_coarse", c_double), ("n_s", c_int),
                ("n_s_coarse", c_int)]


class PathPoint(Structure):
    _fields_ = [("value", c_double), ("ok", c_int), ("sigma", c_double), ("freq_Hz", c_double),
                ("tip_x", c_double), ("tip_y", c_double)]


class FitKey(Structure):
    _fields_ = [("name", c_char_p), ("unit", c_char_p), ("log_scale", c_int), ("start", c_double),
                ("value", c_double), ("se", c_double), ("lo95", c_double), ("hi95", c_double),
                ("at_bound", c_int)]


ROW_FN = CFUNCTYPE(c_int, c_void_p, POINTER(c_double), c_int)
PROGRESS_FN = CFUNCTYPE(None, c_void_p, c_double, c_double, c_long, c_double)

H = c_void_p
PH = POINTER(c_void_p)


def _proto(name, res, *args):
    f = getattr(lib, name)
    f.restype = res
    f.argtypes = list(args)


for _n, _r, _a in [
    ("lcebeam_version", c_char_p, ()), ("lcebeam_build", c_char_p, ()),
    ("lcebeam_version_number", c_int, ()), ("lcebeam_strerror", c_char_p, (c_int,)),
    ("lcebeam_live_blocks", c_long, ()), ("lcebeam_nkeys", c_int, ()), ("lcebeam_key_info", c_int, (c_int, POINTER(Key))),
    ("lcebeam_key_find", c_int, (c_char_p,)), ("lcebeam_nscenes", c_int, ()),
    ("lcebeam_scene_builtin_name", c_char_p, (c_int,)),
    ("lcebeam_scene_new", c_int, (PH, c_char_p, c_size_t)),
    ("lcebeam_scene_load", c_int, (c_char_p, PH, c_char_p, c_size_t)),
    ("lcebeam_scene_load_builtin", c_int, (c_char_p, PH, c_char_p, c_size_t)),
    ("lcebeam_scene_load_string", c_int, (c_char_p, c_char_p, c_size_t, PH, c_char_p, c_size_t)),
    ("lcebeam_scene_copy", c_int, (H, PH)), ("lcebeam_scene_free", None, (H,)),
    ("lcebeam_scene_set", c_int, (H, c_char_p, c_char_p)),
    ("lcebeam_scene_get", c_int, (H, c_char_p, c_char_p, c_size_t)),
    ("lcebeam_scene_name", c_char_p, (H,)), ("lcebeam_scene_validate", c_int, (H,)),
    ("lcebeam_scene_nwarnings", c_int, (H,)), ("lcebeam_scene_warning", c_char_p, (H, c_int)),
    ("lcebeam_scene_write", c_int, (H, c_char_p, c_size_t)), ("lcebeam_scene_errmsg", c_char_p, (H,)),
    ("lcebeam_run_new", c_int, (H, PH, c_char_p, c_size_t)), ("lcebeam_run_free", None, (H,)),
    ("lcebeam_run_set_row_fn", c_int, (H, ROW_FN, c_void_p)),
    ("lcebeam_run_set_progress_fn", c_int, (H, PROGRESS_FN, c_void_p)),
    ("lcebeam_run_cancel", None, (H,)), ("lcebeam_run_set_output", c_int, (H, c_char_p, c_int)),
    ("lcebeam_run_advance", c_int, (H, c_double)), ("lcebeam_run_solve", c_int, (H,)),
    ("lcebeam_run_time", c_double, (H,)), ("lcebeam_run_t_end", c_double, (H,)),
    ("lcebeam_run_done", c_int, (H,)), ("lcebeam_run_status", c_int, (H,)),
    ("lcebeam_run_ncols", c_int, (H,)), ("lcebeam_run_column_name", c_char_p, (H, c_int)),
    ("lcebeam_run_nrows", c_long, (H,)),
    ("lcebeam_run_copy_column", c_int, (H, c_char_p, POINTER(c_double), c_long, POINTER(c_long))),
    ("lcebeam_run_summary", c_int, (H, c_char_p, c_size_t)),
    ("lcebeam_run_get_stats", c_int, (H, POINTER(Stats))),
    ("lcebeam_run_nwarnings", c_int, (H,)), ("lcebeam_run_warning", c_char_p, (H, c_int)),
    ("lcebeam_run_errmsg", c_char_p, (H,)),
    ("lcebeam_stability_new", c_int, (H, PH, c_char_p, c_size_t)), ("lcebeam_stability_free", None, (H,)),
    ("lcebeam_stability_nmodes", c_int, (H,)), ("lcebeam_stability_mode", c_int, (H, c_int, POINTER(Mode))),
    ("lcebeam_stability_steady", c_int, (H, POINTER(Steady))),
    ("lcebeam_stability_rod_omega", POINTER(c_double), (H, POINTER(c_int))),
    ("lcebeam_find_new", c_int, (H, c_char_p, c_double, c_double, c_int, c_int, PH, c_char_p, c_size_t)),
    ("lcebeam_find_free", None, (H,)), ("lcebeam_find_ncrossings", c_int, (H,)),
    ("lcebeam_find_crossing", c_int, (H, c_int, POINTER(Crossing))), ("lcebeam_find_npath", c_int, (H,)),
    ("lcebeam_find_path", c_int, (H, c_int, POINTER(PathPoint))), ("lcebeam_find_nskipped", c_int, (H,)),
    ("lcebeam_find_note", c_char_p, (H,)),
    ("lcebeam_fit_new", c_int, (H, c_char_p, c_int, c_char_p, c_int, c_int, PH, c_char_p, c_size_t)),
    ("lcebeam_fit_free", None, (H,)), ("lcebeam_fit_nkeys", c_int, (H,)),
    ("lcebeam_fit_param", c_int, (H, c_int, POINTER(FitKey))),
    ("lcebeam_fit_corr", POINTER(c_double), (H, POINTER(c_int))),
    ("lcebeam_fit_chi2", c_double, (H,)), ("lcebeam_fit_dof", c_int, (H,)), ("lcebeam_fit_nobs", c_int, (H,)),
    ("lcebeam_fit_runs", c_int, (H,)), ("lcebeam_fit_iters", c_int, (H,)),
    ("lcebeam_fit_status", c_char_p, (H,)), ("lcebeam_fit_nwarnings", c_int, (H,)),
    ("lcebeam_fit_warning", c_char_p, (H, c_int)), ("lcebeam_fit_ncols", c_int, (H,)),
    ("lcebeam_fit_nrows", c_long, (H,)), ("lcebeam_fit_column_name", c_char_p, (H, c_int)),
    ("lcebeam_fit_column", POINTER(c_double), (H, c_char_p, POINTER(c_long))),
]:
    _proto(_n, _r, *_a)



def errbuf():
    return ctypes.create_string_buffer(2048)
