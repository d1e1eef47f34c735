/* cast.h — the cameras and the raycast of the encoder's tests
 * (test_raycast, test_shade, test_preint). Header-only; each exits on a
 * failure of the library, which is not what these tests check. */
#ifndef VDI_TESTS_ENCODER_CAST_H
#define VDI_TESTS_ENCODER_CAST_H

#include "vdi_encoder.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The default orbit camera of v (vdi_orbit_defaults), orthographic or not,
 * orbited by orbit degrees, w x h. */
static inline void camera(const vdi_volume *v, uint32_t w, uint32_t h, int ortho, double orbit,
                          vdi_header *cam)
{
    double bmin[3], bmax[3];
    vdi_orbit o;
    vdi_volume_bounds(v, bmin, bmax);
    vdi_orbit_defaults(&o);
    o.ortho = ortho;
    o.orbit_deg = orbit;
    memset(cam, 0, sizeof *cam);
    if (vdi_camera_orbit(&o, bmin, bmax, w, h, cam) != VDI_OK) {
        fprintf(stderr, "camera failed\n");
        exit(1);
    }
    cam->width = w;
    cam->height = h;
}

/* An orthographic camera at azimuth and elevation 0 (looking along the
 * volume's x axis: each pixel's ray runs along one row of voxels), w x h. */
static inline void camera_axis(const vdi_volume *v, uint32_t w, uint32_t h, vdi_header *cam)
{
    double bmin[3], bmax[3];
    vdi_orbit o;
    vdi_volume_bounds(v, bmin, bmax);
    vdi_orbit_defaults(&o);
    o.azimuth_deg = 0.0;
    o.elevation_deg = 0.0;
    o.ortho = 1;
    memset(cam, 0, sizeof *cam);
    if (vdi_camera_orbit(&o, bmin, bmax, w, h, cam) != VDI_OK) {
        fprintf(stderr, "camera failed\n");
        exit(1);
    }
    cam->width = w;
    cam->height = h;
}

static inline void cast(const vdi_volume *v, const vdi_tf *tf, const vdi_header *cam,
                        const vdi_raycast_options *o, vdi_raycast_output *out)
{
    vdi_enc_error e;
    if (vdi_raycast(v, tf, cam, o, out, &e) != VDI_ENC_OK) {
        fprintf(stderr, "raycast failed: %s\n", e.message);
        exit(1);
    }
}

#endif
