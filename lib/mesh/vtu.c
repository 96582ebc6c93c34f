/* VTK XML unstructured-grid writer (ASCII, readable by ParaView and VisIt). */
#include <string.h>

#include "mesh_internal.h"

aeroserv_status aeroserv_mesh_write_vtu(aeroserv_mesh *m, const char *path, const aeroserv_mesh_field *fields,
                                        size_t n_fields)
{
    if (!m || !path || (n_fields && !fields)) return AEROSERV_ERR_INVALID_ARG;
    return aeroserv__mesh_write_vtu_coords(m, &m->err, path, m->x, m->y, fields, n_fields);
}

aeroserv_status aeroserv__mesh_write_vtu_coords(const aeroserv_mesh *m, aeroserv__err *err, const char *path,
                                                const double *x, const double *y, const aeroserv_mesh_field *fields,
                                                size_t n_fields)
{
    for (size_t f = 0; f < n_fields; f++) {
        const aeroserv_mesh_field *fd = fields + f;
        if (!fd->name || !fd->values || fd->n_components < 1 || fd->n_components > 3)
            return aeroserv__fail(err, AEROSERV_ERR_INVALID_ARG, "%s: field %zu (%s) is malformed", path, f,
                                  fd->name ? fd->name : "unnamed");
        for (const char *c = fd->name; *c; c++)
            if (*c == '"' || *c == '<' || *c == '>' || *c == '&')
                return aeroserv__fail(err, AEROSERV_ERR_INVALID_ARG,
                                      "%s: field name '%s' holds a character not allowed in XML", path, fd->name);
    }
    aeroserv__outfile o;
    aeroserv_status st = aeroserv__outfile_open(err, &o, path);
    if (st != AEROSERV_OK) return st;
    FILE *F = o.f;
    fprintf(F, "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" "
               "byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n");
    fprintf(F, "<Piece NumberOfPoints=\"%zu\" NumberOfCells=\"%zu\">\n", m->nn, m->nc);
    fprintf(F, "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n");
    for (size_t i = 0; i < m->nn; i++) fprintf(F, "%.15g %.15g 0\n", x[i], y[i]);
    fprintf(F, "</DataArray>\n</Points>\n<Cells>\n");
    fprintf(F, "<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">\n");
    for (size_t c = 0; c < m->nc; c++) {
        const int *cn = m->cell_nodes + 4 * c;
        if (m->cell_type[c] == AEROSERV_CELL_QUAD)
            fprintf(F, "%d %d %d %d\n", cn[0], cn[1], cn[2], cn[3]);
        else
            fprintf(F, "%d %d %d\n", cn[0], cn[1], cn[2]);
    }
    fprintf(F, "</DataArray>\n<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">\n");
    size_t off = 0;
    for (size_t c = 0; c < m->nc; c++) {
        off += m->cell_type[c] == AEROSERV_CELL_QUAD ? 4 : 3;
        fprintf(F, "%zu\n", off);
    }
    fprintf(F, "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
    for (size_t c = 0; c < m->nc; c++) fprintf(F, "%d\n", m->cell_type[c] == AEROSERV_CELL_QUAD ? 9 : 5);
    fprintf(F, "</DataArray>\n</Cells>\n<PointData>\n");
    for (size_t f = 0; f < n_fields; f++) {
        const aeroserv_mesh_field *fd = fields + f;
        int nc = fd->n_components == 2 ? 3 : fd->n_components;
        fprintf(F, "<DataArray type=\"Float64\" Name=\"%s\" NumberOfComponents=\"%d\" format=\"ascii\">\n",
                fd->name, nc);
        for (size_t i = 0; i < m->nn; i++) {
            const double *v = fd->values + i * (size_t)fd->n_components;
            if (fd->n_components == 1)
                fprintf(F, "%.12g\n", v[0]);
            else if (fd->n_components == 2)
                fprintf(F, "%.12g %.12g 0\n", v[0], v[1]);
            else
                fprintf(F, "%.12g %.12g %.12g\n", v[0], v[1], v[2]);
        }
        fprintf(F, "</DataArray>\n");
    }
    fprintf(F, "</PointData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    return aeroserv__outfile_commit(err, &o);
}
