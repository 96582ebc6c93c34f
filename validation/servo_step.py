#!/usr/bin/env python3
"""The servo's step response with the section held and no air (docs/validation.md 6.8):
the flap equation of the library (aeroserv_structure_get_derivative with flap_servo and
hold_section) integrated by classical RK4 at T/4000 over three servo periods, against the
analytical response of a damped oscillator of frequency omega_s and damping ratio zeta_s, for
zeta_s = 0.3 and the default 0.7. Prints the largest error; writes docs/img/servo_step.png.

    PYTHONPATH=build/python /usr/bin/python3 validation/servo_step.py [OUT.png]
"""
import math
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import aeroserv
from aeroserv import ffi, lib

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "..", "docs", "img", "servo_step.png")
STEP = 0.01  # rad


def response(ws, zs):
    s = aeroserv.Structure(n_dof=3, flap_servo=1, hold_section=1, omega_beta_ratio=ws, zeta_beta=zs,
                           x_beta=0.008, r_beta2=0.0036)
    w = ws * s.omega_alpha
    wd = w * math.sqrt(1 - zs * zs)
    T = 2 * math.pi / w
    dt = T / 4000
    ref = ffi.new("double[2]", [STEP, 0.0])
    y = np.zeros(7)
    k = [np.zeros(7) for _ in range(4)]
    tmp = np.zeros(7)

    def deriv(src, dst):
        st = lib.aeroserv_structure_get_derivative(s._p(), ffi.cast("double *", ffi.from_buffer(src)), ffi.NULL,
                                                   ref, ffi.cast("double *", ffi.from_buffer(dst)))
        assert st == lib.AEROSERV_OK

    t = np.arange(12001) * dt
    beta = np.zeros(t.size)
    for n in range(12000):
        deriv(y, k[0])
        np.add(y, 0.5 * dt * k[0], out=tmp); deriv(tmp, k[1])
        np.add(y, 0.5 * dt * k[1], out=tmp); deriv(tmp, k[2])
        np.add(y, dt * k[2], out=tmp); deriv(tmp, k[3])
        y += dt / 6 * (k[0] + 2 * k[1] + 2 * k[2] + k[3])
        assert y[0] == 0 and y[1] == 0 and y[3] == 0 and y[4] == 0  # the section held exactly
        beta[n + 1] = y[2]
    exact = STEP * (1 - np.exp(-zs * w * t) * (np.cos(wd * t) + zs / math.sqrt(1 - zs * zs) * np.sin(wd * t)))
    return t / T, beta, exact


fig, (a1, a2) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
for zs, c in ((0.3, "C0"), (0.7, "C1")):
    tt, b, ex = response(5.0, zs)
    err = np.abs(b - ex).max()
    print("servo step, section held, omega_s/omega_alpha 5, zeta_s %.1f: max |beta - exact| = %.3g rad "
          "(of a %.2g rad step), overshoot %.2f %%" % (zs, err, STEP, 100 * (b.max() / STEP - 1)))
    a1.plot(tt, b / STEP, color=c, lw=2, label="library, ζ_s = %.1f" % zs)
    a1.plot(tt[::200], ex[::200] / STEP, "k.", ms=4)
    a2.semilogy(tt[1:], np.maximum(np.abs(b - ex)[1:] / STEP, 1e-18), color=c, lw=1, label="ζ_s = %.1f" % zs)
a1.plot([], [], "k.", label="analytical (damped oscillator)")
a1.set_ylabel("β / step")
a1.legend(fontsize=9)
a1.set_title("Servo step response, section held, no air (ω_s/ω_α = 5)", fontsize=10)
a2.set_ylabel("|error| / step")
a2.set_xlabel("t / servo period")
a2.legend(fontsize=9)
fig.tight_layout()
tmp = OUT + ".tmp.png"
fig.savefig(tmp, dpi=100)
os.replace(tmp, OUT)
print("plot:", OUT)
