/* vtk_camera.c — `vtk_camera FILE.vdi FRAMES ANGLE…`: the generating camera
 * of a .vdi header, turned by each ANGLE + k degrees (k = 0 … FRAMES-1)
 * about the header's up axis through the box centre (vdi_camera_rotate, as
 * `vdi render --orbit` and `vdi raycast --orbit` turn it), written as the
 * parameters of a vtkCamera, one JSON object on stdout, for bench-web's
 * vtk.js page (bench/web/vtk_bench.js).
 *
 * The mapping (format/camera.c's model to vtkCamera):
 *   position    the eye, inverse(view) applied to the origin;
 *   focalPoint  the eye plus the view direction -(row 2 of view) times the
 *               planar depth of the box centre (any positive distance gives
 *               the same view; this one keeps vtk.js's focal distance
 *               meaningful);
 *   viewUp      row 1 of view (orthogonal to the view direction already, so
 *               vtkCamera's orthogonalisation changes nothing);
 *   viewAngle   the vertical field of view 2 atan(1 / proj[5]) in degrees
 *               (vtkCamera's viewAngle is vertical: UseHorizontalViewAngle
 *               is off by default);
 *   clippingRange  near and far of proj (perspective: n = P14 / (P10 - 1),
 *               f = P14 / (P10 + 1)); orthographic files give parallelScale
 *               1 / proj[5] and parallelProjection true instead.
 * Both viewers use square canvases of the file's size, so the aspect (the
 * canvas's, in vtk.js) is the file's. */
#include "vdi.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#define PI 3.14159265358979323846

static int fail(const char *what, const char *why)
{
    fprintf(stderr, "vtk_camera: %s: %s\n", what, why);
    return 2;
}

static void vec(const char *name, const double v[3], const char *sep)
{
    printf("\"%s\":[%.17g,%.17g,%.17g]%s", name, v[0], v[1], v[2], sep);
}

static void camera(const vdi_header *h, double deg, const char *sep)
{
    double view[16], inv[16], eye[3], fwd[3], up[3], c[3], foc[3], depth;
    int i;
    vdi_camera_rotate(h->view, h->up, h->bounds_min, h->bounds_max, deg, view);
    vdi_mat4_invert(view, inv);
    for (i = 0; i < 3; i++) {
        eye[i] = inv[12 + i];
        fwd[i] = -view[2 + 4 * i];
        up[i] = view[1 + 4 * i];
        c[i] = 0.5 * (h->bounds_min[i] + h->bounds_max[i]);
    }
    depth = -(view[2] * c[0] + view[6] * c[1] + view[10] * c[2] + view[14]);
    if (!(depth > 0.0))
        depth = 1.0;
    for (i = 0; i < 3; i++)
        foc[i] = eye[i] + depth * fwd[i];
    printf("{\"angle\":%.17g,", deg);
    vec("position", eye, ",");
    vec("focalPoint", foc, ",");
    vec("viewUp", up, ",");
    if (h->projection == VDI_PERSPECTIVE) {
        const double *P = h->proj;
        printf("\"parallelProjection\":false,\"viewAngle\":%.17g,"
               "\"clippingRange\":[%.17g,%.17g]}%s",
               2.0 * atan(1.0 / P[5]) * 180.0 / PI, P[14] / (P[10] - 1.0),
               P[14] / (P[10] + 1.0), sep);
    } else {
        const double *P = h->proj;
        /* P10 = -2 / (f - n), P14 = -(f + n) / (f - n) */
        double fn = -2.0 / P[10], sum = -P[14] * fn;
        printf("\"parallelProjection\":true,\"parallelScale\":%.17g,"
               "\"clippingRange\":[%.17g,%.17g]}%s",
               1.0 / P[5], 0.5 * (sum - fn), 0.5 * (sum + fn), sep);
    }
}

int main(int argc, char **argv)
{
    FILE *f;
    long size;
    void *data;
    vdi_reader *rd = NULL;
    vdi_error err;
    const vdi_header *h;
    int frames, a, k;

    if (argc < 4 || (frames = atoi(argv[2])) < 1) {
        fprintf(stderr, "usage: vtk_camera FILE.vdi FRAMES ANGLE...\n");
        return 1;
    }
    if (!(f = fopen(argv[1], "rb")) || fseek(f, 0, SEEK_END) != 0 || (size = ftell(f)) <= 0 ||
        fseek(f, 0, SEEK_SET) != 0)
        return fail(argv[1], "cannot read");
    if (!(data = malloc((size_t)size)) || fread(data, 1, (size_t)size, f) != (size_t)size) {
        fclose(f);
        free(data);
        return fail(argv[1], "cannot read");
    }
    fclose(f);
    if (vdi_reader_open(data, (size_t)size, NULL, &rd, &err) != VDI_OK) {
        free(data);
        return fail(argv[1], err.message);
    }
    h = vdi_reader_header(rd);
    printf("{\"width\":%u,\"height\":%u,", h->width, h->height);
    vec("bounds_min", h->bounds_min, ",");
    vec("bounds_max", h->bounds_max, ",");
    vec("up", h->up, ",");
    printf("\"frames\":%d,\"angles\":[", frames);
    for (a = 3; a < argc; a++) {
        printf("{\"orbit\":%.17g,\"cameras\":[", atof(argv[a]));
        for (k = 0; k < frames; k++)
            camera(h, atof(argv[a]) + k, k + 1 < frames ? "," : "");
        printf("]}%s", a + 1 < argc ? "," : "");
    }
    printf("]}\n");
    vdi_reader_close(rd);
    free(data);
    return 0;
}
