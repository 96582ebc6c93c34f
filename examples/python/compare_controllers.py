#!/usr/bin/env python3
"""Two control laws on the demo's flutter: the paper's adaptive LQ and a law written here.

The demo case (cases/demo_suppression.ini: NACA 0012 section of the paper's Fig. 8 at M 0.85,
U 4, a 20-degree limit cycle in the open loop) is run three times through the library's
closed loop: the open loop, the adaptive LQ (the sampled filtered acceleration, an ARMA model
learnt on line, docs/closed-loop.md), and a fixed-gain law written in Python. The law is a
pitch-rate damper designed from the linear (Theodorsen) flutter solution: at the flutter
frequency omega_f of `aeroserv.linflutter` the flap moves `gain` times the pitch amplitude, in
phase with the pitch rate (flap trailing edge down while pitching nose up, whose nose-down
hinge-side lift opposes the motion; signs in docs/theory.md §1):

    beta = gain * alphadot / omega_f

It reads the section's pitch rate (an ideal rate gyro), which the adaptive LQ does not have:
the comparison is of what a designer can do with a state sensor against what the paper's loop
does with one accelerometer. Both commands go through the same clamp (beta_max) and actuator.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/compare_controllers.py [--quick]
        [--gain G] [--out DIR]

--quick runs a coarse mesh and 60 samples (seconds; the test suite's run); the default, the
demo case as it is (200 samples on the 4 096-node mesh; about seven minutes on one core for
the three runs at the case's former 8 flow steps per sample, more at its 16). Prints each
law's verdict and the plot's path.

What it shows on the demo case (measured, docs/python.md): neither law suppresses this
flutter. The open loop ends in a 20.1-degree limit cycle; the adaptive LQ in 18.9 degrees
(the paper's set-up in the time-step limit, docs/validation.md 7.0); the damper, engaged
after the same 24 learning samples, does not hold the flutter the learning excites and the
section reaches an 18.6-degree limit cycle before the disturbance (gains -1, 0.3 and 1 all
end at 18-20 degrees: with beta_max = 2 degrees and the paper's rate limit the flap saturates).
On the coarse --quick mesh the same damper keeps the pitch below 0.5 degree: a law tuned on
a coarse model fails on the converged one, which is the point of trying laws against CFD.
"""
import argparse
import math
import os
import sys

import matplotlib
import matplotlib.pyplot as plt

import aeroserv

DEG = 180.0 / math.pi
HERE = os.path.dirname(os.path.abspath(__file__))
CASE = os.path.join(HERE, "..", "..", "cases", "demo_suppression.ini")
QUICK = {"mesh.n_surface": 48, "mesh.n_layers": 12, "mesh.first_height": 0.02, "control.samples": 60,
         "control.disturb_after": 20, "control.dual_max_inner": 20, "steady.orders": 5}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="coarse mesh, 60 samples")
    ap.add_argument("--gain", type=float, default=1.0, help="flap per pitch amplitude at omega_f (default 1)")
    ap.add_argument("--out", default="out/compare_controllers", help="output folder")
    a = ap.parse_args()
    overrides = QUICK if a.quick else {}

    case = aeroserv.Case(CASE, overrides)
    lin = aeroserv.linflutter(case.linflutter_section())
    omega_alpha = 2 * case["flow.mach"] / case["structure.u_reduced"]  # flow time (docs/theory.md)
    omega_f = lin["omega_ratio"] * omega_alpha
    print("linear flutter: U_f %.3f, omega_f/omega_alpha %.3f" % (lin["u_flutter"], lin["omega_ratio"]))

    def pitch_rate_damper(inp):
        return a.gain * inp.qdot[1] / omega_f  # radians; the loop clamps to beta_max

    runs = {}
    for name, kw in (("open loop", {"open_loop": True}), ("adaptive LQ", {}),
                     ("fixed gain", {"control_law": pitch_rate_damper})):
        run = aeroserv.ClosedLoop.from_case(case, **kw)
        res = run.run()
        runs[name] = (run.samples(), res)
        env = res["envelope"]
        print("%s: %s, pitch amplitude %.3f deg before the disturbance, %.3f deg in the last period; "
              "%d of %d steps at the inner cap" % (name, res["verdict"], env["before"] * DEG, env["last"] * DEG,
                                                  res["unconverged"], res["steps"]))
        run.close()

    os.makedirs(a.out, exist_ok=True)
    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    period = 2 * math.pi / omega_alpha
    colour = {"open loop": "0.5", "adaptive LQ": "C0", "fixed gain": "C1"}
    for name, (s, res) in runs.items():
        t = s["t"] / period
        ax1.plot(t, s["alpha"] * DEG, color=colour[name], label="%s (%s)" % (name, res["verdict"]), lw=1)
        if name != "open loop":
            ax2.plot(t, s["command"] * DEG, color=colour[name], label=name, lw=1)
    disturb = case["control.disturb_after"] + case["control.learning"]
    for ax in (ax1, ax2):
        ax.axvline(runs["adaptive LQ"][0]["t"][min(disturb, len(runs["adaptive LQ"][0]["t"]) - 1)] / period,
                   color="grey", ls=":", lw=0.8)
    ax1.set_ylabel("pitch (deg)")
    ax2.set_ylabel("flap command (deg)")
    ax2.set_xlabel("pitch periods")
    ax1.legend(fontsize=8)
    ax2.legend(fontsize=8)
    ax1.set_title("Demo case%s: adaptive LQ against a pitch-rate damper (gain %g)" %
                  (" (quick)" if a.quick else "", a.gain), fontsize=10)
    fig.tight_layout()
    png = os.path.join(a.out, "compare_controllers.png")
    tmp = png + ".tmp.png"
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, png)  # atomically
    print("plot: %s" % png)
    return 0


if __name__ == "__main__":
    matplotlib.use(os.environ.get("MPLBACKEND", "Agg"))
    sys.exit(main())
