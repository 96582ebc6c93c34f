"""Read a ParaView .pvd series back with VTK's XML reader (Debian's python3-vtk9) and check
it: the snapshot files named in time order, each with the expected number of points, the
flow arrays, and moving points when the series should move.

    read_series.py FILE.pvd N_POINTS N_SNAPSHOTS [moving]
"""
import os
import sys
import xml.etree.ElementTree as ET

from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader


def main():
    pvd, n_points, n_snap = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    moving = len(sys.argv) > 4 and sys.argv[4] == "moving"
    root = ET.parse(pvd).getroot()
    assert root.tag == "VTKFile" and root.get("type") == "Collection", "not a VTK collection"
    sets = root.find("Collection").findall("DataSet")
    assert len(sets) == n_snap, "%d snapshots, %d expected" % (len(sets), n_snap)
    times = [float(d.get("timestep")) for d in sets]
    assert all(b > a for a, b in zip(times, times[1:])), "times not increasing: %s" % times
    first, moved = None, 0.0
    for d in sets:
        path = os.path.join(os.path.dirname(pvd), d.get("file"))
        r = vtkXMLUnstructuredGridReader()
        r.SetFileName(path)
        r.Update()
        g = r.GetOutput()
        assert g.GetNumberOfPoints() == n_points, "%s: %d points" % (path, g.GetNumberOfPoints())
        pd = g.GetPointData()
        names = {pd.GetArrayName(i) for i in range(pd.GetNumberOfArrays())}
        for a in ("density", "pressure", "mach", "cp", "velocity"):
            assert a in names, "%s: no array %s (%s)" % (path, a, sorted(names))
        m = pd.GetArray("mach").GetRange()
        assert 0.0 <= m[0] < m[1] < 3.0, "%s: Mach range %s" % (path, m)
        pts = g.GetPoints()
        p = [pts.GetPoint(i) for i in range(0, n_points, max(1, n_points // 50))]
        if first is None:
            first = p
        moved = max([moved] + [abs(a[0] - b[0]) + abs(a[1] - b[1]) for a, b in zip(p, first)])
    if moving:
        assert moved > 1e-6, "the grid does not move across the series (%g)" % moved
    print("series %s: %d snapshots of %d points, times %g .. %g, arrays read by VTK"
          % (os.path.basename(pvd), len(sets), n_points, times[0], times[-1]))


if __name__ == "__main__":
    main()
