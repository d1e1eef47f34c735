/* kiosk_state.h — the kiosk's timing, apart from any window system so that
 * a unit test can drive it with a made-up clock.
 *
 * Auto mode: the view swings gently about the generating view (yaw =
 * swing * sin(2 pi t / period), the CLI's --orbit) and the next file comes
 * after `dwell` seconds (an error card after `error_dwell`). Any input
 * (mouse, touch, keys) switches to manual mode: the person steers, the file
 * stays. `idle` seconds after the last input it returns to auto mode,
 * easing from the person's view back into the swing over `ease` seconds,
 * and the file gets a fresh dwell. Times are seconds on any monotonic
 * clock. */
#ifndef VDI_SAMPLES_KIOSK_STATE_H
#define VDI_SAMPLES_KIOSK_STATE_H

#include <stddef.h>
#include "orbit.h"

typedef struct kiosk_options {
    double dwell_s;        /* per file in auto mode; default 20 */
    double error_dwell_s;  /* per error card; default 4 */
    double idle_s;         /* without input before auto resumes; default 8 */
    double ease_s;         /* from the manual view back to the swing; default 1.5 */
    double swing_deg;      /* amplitude of the auto yaw; default 20 */
    double period_s;       /* of the swing; default 16 */
} kiosk_options;

typedef struct kiosk_state {
    kiosk_options opt;     /* resolved */
    int manual;            /* 1 while a person steers */
    int error;             /* the current file shows an error card */
    double auto_start;     /* when the current auto phase began */
    double last_input;
    orbit_view manual_view;  /* the person's view (kiosk_input steers it) */
    orbit_view from_view;    /* the view auto mode eases from */
} kiosk_state;

/* Zero fields of opt take the defaults. */
void kiosk_init(kiosk_state *s, const kiosk_options *opt, double now);
/* A new file (or an error card when error != 0) appears at `now`. */
void kiosk_new_file(kiosk_state *s, int error, double now);
/* Input at `now`; the gesture itself is applied to s->manual_view by the
 * caller (orbit_drag, orbit_wheel, orbit_pan). */
void kiosk_input(kiosk_state *s, double now);
/* The view to draw at `now`; returns 1 when it is time for the next file. */
int kiosk_update(kiosk_state *s, double now, orbit_view *view);

/* Of the sorted `names`, the first that sorts after `current` (NULL: the
 * first); wraps around. -1 when n == 0. */
int kiosk_next_index(const char *const *names, size_t n, const char *current);

#endif
