#!/usr/bin/python3
"""Animate a closed-loop run: the Mach field near the airfoil from a ParaView series
(closedloop_fields.pvd, [output] fields_every) beside the pitch history, as an animated GIF
made by gnuplot. Reads the VTU snapshots with VTK's Python reader (Debian's python3-vtk9).

    animate_series.py RUN_DIR OUT.gif [TITLE]

RUN_DIR holds closedloop_fields.pvd, its snapshots and closedloop_steps.csv. Writes
OUT.gif, and OUT.frame.png (the snapshot at the largest pitch) to look at one frame.
"""
import os
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader

WINDOW = (-0.4, 1.4, -0.55, 0.55)  # x, y range in chords around the airfoil


def snapshots(pvd):
    root = ET.parse(pvd).getroot()
    base = os.path.dirname(pvd)
    return [(float(d.get("timestep")), os.path.join(base, d.get("file")))
            for d in root.find("Collection").findall("DataSet")]


def mach_points(path):
    r = vtkXMLUnstructuredGridReader()
    r.SetFileName(path)
    r.Update()
    g = r.GetOutput()
    mach = g.GetPointData().GetArray("mach")
    x0, x1, y0, y1 = WINDOW
    out = []
    for i in range(g.GetNumberOfPoints()):
        x, y, _ = g.GetPoint(i)
        if x0 <= x <= x1 and y0 <= y <= y1:
            out.append((x, y, mach.GetValue(i)))
    return out


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    run, gif = sys.argv[1], sys.argv[2]
    title = sys.argv[3] if len(sys.argv) > 3 else "closed loop"
    snaps = snapshots(os.path.join(run, "closedloop_fields.pvd"))
    steps = os.path.join(run, "closedloop_steps.csv")
    with open(steps) as f:
        head = f.readline().strip().split(",")
        col = {n: i + 1 for i, n in enumerate(head)}
        rows = [line.split(",") for line in f]
    # the pitch period's fraction column and the pitch, for the frame at the largest |alpha|
    it, ia = col["t"] - 1, col["alpha_deg"] - 1
    hist = [(float(r[it]), float(r[ia])) for r in rows if len(r) > ia]
    tmp = tempfile.mkdtemp(prefix="aeroserv_anim_")
    dat = os.path.join(tmp, "frames.dat")
    with open(dat, "w") as f:
        for _, path in snaps:
            for x, y, m in mach_points(path):
                f.write("%.6g %.6g %.5g\n" % (x, y, m))
            f.write("\n\n")
    big = max(range(len(snaps)), key=lambda k: max(
        [abs(a) for t, a in hist if abs(t - snaps[k][0]) < 1e-6] or [0.0]))
    gp = os.path.join(tmp, "anim.gp")
    times = " ".join("%.10g" % t for t, _ in snaps)
    with open(gp, "w") as f:
        f.write("""
times = "%(times)s"
set datafile separator ','
stats '%(steps)s' every ::1 using %(ca)d nooutput
amin = STATS_min; amax = STATS_max
stats '%(steps)s' every ::1 using 2 nooutput
tmax = STATS_max
set datafile separator whitespace
set palette defined (0 '#2040a0', 0.6 '#60c0e0', 0.85 '#f0f0f0', 1.0 '#f0a030', 1.4 '#c02020')
set cbrange [0:1.4]
set size ratio -1
do for [pass = 1:2] {
  if (pass == 1) { set terminal gif animate delay 12 size 1200,480 font 'sans,10'; set output '%(gif)s'; first = 0; last = words(times) - 1 }
  if (pass == 2) { set terminal pngcairo size 1200,480 font 'sans,10'; set output '%(png)s'; first = %(big)d; last = %(big)d }
  do for [i = first:last] {
    T = real(word(times, i + 1))
    set multiplot layout 1,2 title sprintf("%(title)s, t = %%.1f c/a_{/Symbol \\245}", T)
    set size ratio -1
    set xrange [%(x0)g:%(x1)g]; set yrange [%(y0)g:%(y1)g]
    set xlabel 'x/c'; set ylabel 'y/c'; set cblabel 'Mach number'
    set title 'Mach number near the airfoil (shocks: the sharp colour steps)'
    plot '%(dat)s' index i using 1:2:3 with points pt 7 ps 0.45 palette notitle
    set size noratio
    set xrange [0:tmax]; set yrange [amin * 1.1 - 0.1:amax * 1.1 + 0.1]
    set xlabel 'flow time t a_{/Symbol \\245}/c'; set ylabel 'pitch {/Symbol a} (deg)'
    set title 'pitch history'
    set datafile separator ','
    plot '%(steps)s' every ::1 using 2:($2 <= T ? $%(ca)d : 1/0) with lines lw 1.5 lc rgb '#c03020' notitle
    set datafile separator whitespace
    unset multiplot
  }
  set output
}
""" % dict(times=times, steps=steps, ca=col["alpha_deg"], gif=gif, png=gif[:-4] + ".frame.png" if gif.endswith(".gif")
           else gif + ".frame.png", big=big, dat=dat, title=title, x0=WINDOW[0], x1=WINDOW[1], y0=WINDOW[2],
           y1=WINDOW[3]))
    subprocess.run(["gnuplot", gp], check=True)
    print("animate_series: %d frames of the Mach field and the pitch: %s" % (len(snaps), gif))


if __name__ == "__main__":
    main()
