"""libaeroserv from Python: transonic aeroservoelastic simulation (Euler flow about an airfoil
with a trailing-edge flap, a typical section, a deforming mesh, an adaptive flutter-suppression
loop).

A thin layer over the C library (cffi, ABI mode): every object is a library handle, freed by
``close()``, a ``with`` block or the garbage collector; every failure raises AeroservError with
the library's status and text. Units are the library's (docs/theory.md): lengths in chords,
time in chord / a∞, angles in radians; case files keep their own units and are converted by the
case binding (``Case.*_params()``). Guide: docs/python.md.

    >>> import aeroserv
    >>> case = aeroserv.Case("cases/naca0012_steady_m080_a125.ini")
    >>> flow = aeroserv.Flow(case.mesh(), case.flow_params(aeroelastic=False))
    >>> report = flow.solve_steady(case.steady_params())
    >>> flow.loads["cl"]
"""
from ._lib import AeroservError, NotConvergedError, Params, ffi, lib
from ._geometry import Airfoil, Mesh
from ._case import Case
from ._flow import FIELDS, Coupled, Deformer, Flow, Structure, VtuSeries
from ._control import (PHASE, RESPONSE, VERDICT, Actuator, ClosedLoop, ControlInput, Controller, Ensemble,
                       Estimator, Filter, FlutterSearch, Forced, OpenLoop, classify, linflutter, pk_sweep, theodorsen)

__version__ = ffi.string(lib.aeroserv_version_string()).decode()

__all__ = ["AeroservError", "NotConvergedError", "Params", "Airfoil", "Mesh", "Case", "Flow", "VtuSeries",
           "Structure", "Deformer", "Coupled", "Filter", "Actuator", "Estimator", "Controller", "ClosedLoop",
           "Ensemble", "ControlInput", "OpenLoop", "Forced", "FlutterSearch", "linflutter", "pk_sweep", "theodorsen",
           "classify",
           "FIELDS", "RESPONSE", "VERDICT", "PHASE", "__version__"]
