/* orbit.h — the interactive camera of the viewer and the kiosk, kept apart
 * from any window system so that a unit test can check it.
 *
 * A view is the generating camera of the .vdi (its header's view and proj)
 * moved by four numbers. yaw is exactly the `--orbit DEG` of ../shared/CLI.md
 * (vdi_camera_rotate about the header's up axis through the centre of its
 * box), so yaw = D shows what `vdi render FILE --orbit D` shows; pitch turns
 * about the camera's horizontal axis through the centre; zoom divides the
 * distance to the centre (orthographic: scales the view height); pan moves
 * the camera in its image plane. Zero-filled (or orbit_reset) is the
 * generating view. */
#ifndef VDI_SAMPLES_ORBIT_H
#define VDI_SAMPLES_ORBIT_H

#include <stdint.h>
#include "vdi.h"

typedef struct orbit_view {
    double yaw_deg;    /* about the header's up axis; default 0 */
    double pitch_deg;  /* about the camera's x axis through the centre; default 0 */
    double zoom;       /* > 0; 0 means 1 (the generating distance) */
    double pan[2];     /* camera-plane shift in world units; default 0, 0 */
} orbit_view;

void orbit_reset(orbit_view *o);

/* View and projection of the moved camera for a width x height target
 * (the projection keeps the generating vertical extent, reaspected). */
void orbit_matrices(const vdi_header *h, const orbit_view *o, uint32_t width,
                    uint32_t height, double view[16], double proj[16]);

/* World units per pixel in the plane through the box centre, for panning
 * by whole pixels of a target `height` pixels high. */
double orbit_pixel_size(const vdi_header *h, const orbit_view *o, uint32_t height);

/* Mouse gestures, in pixels of motion: drag turns by 0.4 degrees per pixel
 * (right turns the scene to the right, down tilts its top toward the
 * viewer), wheel zooms by 10 % per notch within [1/16, 64]. */
void orbit_drag(orbit_view *o, double dx, double dy);
void orbit_wheel(orbit_view *o, double notches);
void orbit_pan(orbit_view *o, const vdi_header *h, uint32_t height, double dx,
               double dy);

#endif
