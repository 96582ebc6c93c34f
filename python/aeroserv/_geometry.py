"""Airfoils and meshes."""
import numpy as np

from ._lib import ErrorText, Handle, dptr, ffi, iptr, lib, params, text


def _struct_dict(s):
    out = {}
    for f, _ in ffi.typeof(s).fields:
        v = getattr(s, f)
        if isinstance(v, ffi.CData) and ffi.typeof(v).kind == "array" and ffi.typeof(v).item.cname == "char":
            v = ffi.string(v).decode()
        out[f] = v
    return out


class Airfoil(Handle):
    """An airfoil section: a built-in family (``Airfoil("NACA0012")``, ``"NACA64A006"``) or a
    Selig ordinate file (``Airfoil(file="naca0012.dat")``); further keywords are members of
    aeroserv_airfoil_params (docs/api.md)."""

    _destroy = "aeroserv_airfoil_destroy"
    _last_error = "aeroserv_airfoil_last_error"

    def __init__(self, name=None, file=None, **kwargs):
        p = params("airfoil", name=name, file=file, **kwargs)
        err = ErrorText(p.c)
        out = ffi.new("aeroserv_airfoil **")
        err.raise_for(lib.aeroserv_airfoil_create(p.c, out))
        super().__init__(out[0])

    @classmethod
    def from_points(cls, x, y, **kwargs):
        """An airfoil through the points (x, y), in Selig order (upper TE → LE → lower TE)."""
        x = np.ascontiguousarray(x, dtype=np.float64)
        y = np.ascontiguousarray(y, dtype=np.float64)
        if x.shape != y.shape or x.ndim != 1:
            raise ValueError("x and y must be 1-D arrays of one length")
        p = params("airfoil", **kwargs)
        err = ErrorText(p.c)
        out = ffi.new("aeroserv_airfoil **")
        err.raise_for(lib.aeroserv_airfoil_create_from_points(dptr(x), dptr(y), x.size, p.c, out))
        self = cls.__new__(cls)
        Handle.__init__(self, out[0])
        return self

    @property
    def info(self):
        """name, max_thickness, max_camber, te_gap, symmetric."""
        i = ffi.new("aeroserv_airfoil_info *")
        self._check(lib.aeroserv_airfoil_get_info(self._p(), i))
        return _struct_dict(i[0])

    def y(self, x):
        """(y_upper, y_lower) at chordwise station x (chords)."""
        yu, yl = ffi.new("double *"), ffi.new("double *")
        self._check(lib.aeroserv_airfoil_get_y(self._p(), float(x), yu, yl))
        return yu[0], yl[0]


class Mesh(Handle):
    """A 2-D mesh: ``Mesh.generate(airfoil, n_surface=..., ...)``, ``Mesh.read(path)`` or
    ``case.mesh()``. Node coordinates are in chords."""

    _destroy = "aeroserv_mesh_destroy"
    _last_error = "aeroserv_mesh_last_error"

    @classmethod
    def _wrap(cls, ptr, parents=()):
        self = cls.__new__(cls)
        Handle.__init__(self, ptr, parents)
        return self

    @classmethod
    def generate(cls, airfoil, **kwargs):
        """The O-mesh generator; keywords are members of aeroserv_mesh_gen_params."""
        p = params("mesh_gen", airfoil=airfoil, **kwargs)
        err = ErrorText(p.c)
        out = ffi.new("aeroserv_mesh **")
        err.raise_for(lib.aeroserv_mesh_create_generated(p.c, out))
        return cls._wrap(out[0])  # the mesh keeps no pointer to the airfoil

    @classmethod
    def read(cls, path, **kwargs):
        """An SU2 or Gmsh file (by its extension unless ``format`` says); keywords are members of
        aeroserv_mesh_read_params (``wall_markers``, ``farfield_markers``, ``renumber``)."""
        p = params("mesh_read", path=str(path), **kwargs)
        err = ErrorText(p.c)
        out = ffi.new("aeroserv_mesh **")
        err.raise_for(lib.aeroserv_mesh_create_from_file(p.c, out))
        return cls._wrap(out[0])

    @property
    def counts(self):
        """n_nodes, n_cells, n_triangles, n_quads, n_edges, n_boundary_faces, n_wall_nodes, ..."""
        c = ffi.new("aeroserv_mesh_counts *")
        self._check(lib.aeroserv_mesh_get_counts(self._p(), c))
        return _struct_dict(c[0])

    @property
    def n_nodes(self):
        return self.counts["n_nodes"]

    @property
    def quality(self):
        q = ffi.new("aeroserv_mesh_quality *")
        self._check(lib.aeroserv_mesh_get_quality(self._p(), q))
        return _struct_dict(q[0])

    def coords(self):
        """(x, y): node coordinates, two NumPy arrays."""
        n = self.n_nodes
        x, y = np.empty(n), np.empty(n)
        self._check(lib.aeroserv_mesh_get_coords(self._p(), dptr(x), dptr(y), n))
        return x, y

    def cells(self):
        """(type, nodes): the cell types (0 triangle, 1 quad) and an (n_cells, 4) array of node
        ids, counter-clockwise, -1 in the 4th column of a triangle."""
        n = self.counts["n_cells"]
        t, nodes = np.empty(n, dtype=np.intc), np.empty((n, 4), dtype=np.intc)
        self._check(lib.aeroserv_mesh_get_cells(self._p(), iptr(t), iptr(nodes), n))
        return t, nodes

    def edges(self):
        """(nodes, nx, ny): (n_edges, 2) node ids and the dual-face normals."""
        n = self.counts["n_edges"]
        nodes, nx, ny = np.empty((n, 2), dtype=np.intc), np.empty(n), np.empty(n)
        self._check(lib.aeroserv_mesh_get_edges(self._p(), iptr(nodes), dptr(nx), dptr(ny), n))
        return nodes, nx, ny

    def dual_areas(self):
        n = self.n_nodes
        a = np.empty(n)
        self._check(lib.aeroserv_mesh_get_dual_areas(self._p(), dptr(a), n))
        return a

    def wall_nodes(self):
        n = self.counts["n_wall_nodes"]
        ids = np.empty(n, dtype=np.intc)
        self._check(lib.aeroserv_mesh_get_wall_nodes(self._p(), iptr(ids), n))
        return ids

    def markers(self):
        """[(name, bc, n_faces)] of the boundary markers (bc: 1 wall, 2 far field)."""
        out = []
        for i in range(self.counts["n_markers"]):
            name, bc, nf = ffi.new("const char **"), ffi.new("aeroserv_bc *"), ffi.new("size_t *")
            self._check(lib.aeroserv_mesh_get_marker(self._p(), i, name, bc, nf))
            out.append((text(name[0]), int(bc[0]), int(nf[0])))
        return out

    def write_vtu(self, path, fields=None):
        """Write the mesh (and node fields, a dict name → array of n_nodes or (n_nodes, k) values)
        as a VTK .vtu file, atomically."""
        fields = fields or {}
        n = self.n_nodes
        keep = []
        cf = ffi.new("aeroserv_mesh_field[]", max(1, len(fields)))
        for i, (name, v) in enumerate(fields.items()):
            a = np.ascontiguousarray(v, dtype=np.float64)
            if a.shape[0] != n:
                raise ValueError("field %r: %d values for %d nodes" % (name, a.shape[0], n))
            nm = ffi.new("char[]", name.encode())
            keep += [a, nm]
            cf[i].name = nm
            cf[i].values = dptr(a)
            cf[i].n_components = 1 if a.ndim == 1 else a.shape[1]
        self._check(lib.aeroserv_mesh_write_vtu(self._p(), str(path).encode(), cf, len(fields)))

    def write_su2(self, path):
        self._check(lib.aeroserv_mesh_write_su2(self._p(), str(path).encode()))
