/* kiosk_state.c — the kiosk's timing (kiosk_state.h). */
#include <math.h>
#include <string.h>

#include "kiosk_state.h"

#define KIOSK_PI 3.14159265358979323846

void kiosk_init(kiosk_state *s, const kiosk_options *opt, double now)
{
    memset(s, 0, sizeof *s);
    if (opt)
        s->opt = *opt;
    if (s->opt.dwell_s <= 0) s->opt.dwell_s = 20;
    if (s->opt.error_dwell_s <= 0) s->opt.error_dwell_s = 4;
    if (s->opt.idle_s <= 0) s->opt.idle_s = 8;
    if (s->opt.ease_s <= 0) s->opt.ease_s = 1.5;
    if (s->opt.swing_deg <= 0) s->opt.swing_deg = 20;
    if (s->opt.period_s <= 0) s->opt.period_s = 16;
    kiosk_new_file(s, 0, now);
}

void kiosk_new_file(kiosk_state *s, int error, double now)
{
    s->manual = 0;
    s->error = error;
    s->auto_start = now;
    orbit_reset(&s->manual_view);
    orbit_reset(&s->from_view);
}

void kiosk_input(kiosk_state *s, double now)
{
    if (!s->manual) {
        /* the person takes over from whatever auto mode showed */
        kiosk_update(s, now, &s->manual_view);
        s->manual = 1;
    }
    s->last_input = now;
}

static double lerp(double a, double b, double t)
{
    return a + (b - a) * t;
}

int kiosk_update(kiosk_state *s, double now, orbit_view *view)
{
    double t, e;
    if (s->manual) {
        *view = s->manual_view;
        if (now - s->last_input < s->opt.idle_s)
            return 0;
        /* idle long enough: auto mode again, from the person's view */
        s->manual = 0;
        s->from_view = s->manual_view;
        /* ease back the short way round */
        s->from_view.yaw_deg = remainder(s->from_view.yaw_deg, 360.0);
        s->from_view.pitch_deg = remainder(s->from_view.pitch_deg, 360.0);
        s->auto_start = now;
    }
    t = now - s->auto_start;
    orbit_reset(view);
    view->yaw_deg = s->opt.swing_deg * sin(2 * KIOSK_PI * t / s->opt.period_s);
    /* smoothstep from the view auto mode took over from; at a new file
     * from_view is the generating view, so this changes nothing */
    e = t >= s->opt.ease_s ? 1.0 : t <= 0 ? 0.0 : t / s->opt.ease_s;
    e = e * e * (3 - 2 * e);
    view->yaw_deg = lerp(s->from_view.yaw_deg, view->yaw_deg, e);
    view->pitch_deg = lerp(s->from_view.pitch_deg, 0.0, e);
    view->zoom = lerp(s->from_view.zoom, 1.0, e);
    view->pan[0] = lerp(s->from_view.pan[0], 0.0, e);
    view->pan[1] = lerp(s->from_view.pan[1], 0.0, e);
    return t >= (s->error ? s->opt.error_dwell_s : s->opt.dwell_s);
}

int kiosk_next_index(const char *const *names, size_t n, const char *current)
{
    size_t i;
    if (n == 0)
        return -1;
    if (current)
        for (i = 0; i < n; i++)
            if (strcmp(names[i], current) > 0)
                return (int)i;
    return 0;
}
