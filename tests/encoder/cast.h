/* cast.h — the cameras and the raycast of the encoder's tests
 * (test_raycast, test_shade, test_preint). Header-only; each exits on a
 * failure of the library, which is not what these tests check. */
#ifndef VDI_TESTS_ENCODER_CAST_H
#define VDI_TESTS_ENCODER_CAST_H

#include "vdi_encoder.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The camera of orbit o about v's bounds, w x h. */
static inline void camera_of(const vdi_volume *v, const vdi_orbit *o, uint32_t w, uint32_t h,
                             vdi_header *cam)
{
    double bmin[3], bmax[3];
    vdi_volume_bounds(v, bmin, bmax);
    memset(cam, 0, sizeof *cam);
    if (vdi_camera_orbit(o, bmin, bmax, w, h, cam) != VDI_OK) {
        fprintf(stderr, "camera failed\n");
        exit(1);
    }
    cam->width = w;
    cam->height = h;
}

/* The default orbit camera of v (vdi_orbit_defaults), orthographic or not,
 * orbited by orbit degrees, w x h. */
static inline void camera(const vdi_volume *v, uint32_t w, uint32_t h, int ortho, double orbit,
                          vdi_header *cam)
{
    vdi_orbit o;
    vdi_orbit_defaults(&o);
    o.ortho = ortho;
    o.orbit_deg = orbit;
    camera_of(v, &o, w, h, cam);
}

/* An orthographic camera at azimuth and elevation 0 (looking along the
 * volume's x axis: each pixel's ray runs along one row of voxels), w x h. */
static inline void camera_axis(const vdi_volume *v, uint32_t w, uint32_t h, vdi_header *cam)
{
    vdi_orbit o;
    vdi_orbit_defaults(&o);
    o.azimuth_deg = 0.0;
    o.elevation_deg = 0.0;
    o.ortho = 1;
    camera_of(v, &o, w, h, cam);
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
