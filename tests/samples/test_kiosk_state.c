/* test_kiosk_state.c — the kiosk's timing (samples/kiosk/kiosk_state.c)
 * driven by a made-up clock at 60 frames per second: the swing starts at
 * the generating view and stays within its amplitude, files advance after
 * their dwell, input holds the file and the person's view, auto mode
 * resumes after the idle time without a jump, and the next file is found
 * by name with wrap-around. */
#include <math.h>
#include <stdio.h>

#include "kiosk_state.h"

#include "check.h"

static double view_step(const orbit_view *a, const orbit_view *b)
{
    return fabs(a->yaw_deg - b->yaw_deg) + fabs(a->pitch_deg - b->pitch_deg) +
           50 * fabs(a->zoom - b->zoom);
}

int main(void)
{
    kiosk_state s;
    kiosk_options opt = {0};
    orbit_view v, prev;
    double t, dt = 1.0 / 60, big = 0, t_next = -1;
    int k, next;
    const char *names[] = {"a.vdi", "b.vdi", "d.vdi"};

    opt.dwell_s = 10;
    opt.error_dwell_s = 2;
    opt.idle_s = 3;
    kiosk_init(&s, &opt, 100.0);
    CHECK(s.opt.swing_deg == 20 && s.opt.ease_s == 1.5, "defaults not filled");

    /* auto mode: starts exactly at the generating view, swings gently */
    next = kiosk_update(&s, 100.0, &v);
    CHECK(!next && v.yaw_deg == 0 && v.pitch_deg == 0 && v.zoom == 1, "t=0 not generating view");
    prev = v;
    for (k = 1; k <= 60 * 12; k++) {
        t = 100.0 + k * dt;
        next = kiosk_update(&s, t, &v);
        if (next && t_next < 0)
            t_next = t;
        CHECK(fabs(v.yaw_deg) <= 20 + 1e-9, "swing beyond amplitude: %g", v.yaw_deg);
        if (view_step(&v, &prev) > big)
            big = view_step(&v, &prev);
        prev = v;
    }
    CHECK(fabs(t_next - 110.0) < 1.5 * dt, "advance at %g, want 110", t_next);
    /* gentle: under 15 degrees a second (the swing peaks at 7.9 deg/s,
     * the ease-in at the start of a file adds to it) */
    CHECK(big < 0.25, "auto step of %g degrees in one frame", big);

    /* an error card goes after error_dwell */
    kiosk_new_file(&s, 1, 200.0);
    CHECK(!kiosk_update(&s, 201.9, &v) && kiosk_update(&s, 202.01, &v), "error dwell");

    /* input at 5 s into a file: the file stays while the person steers */
    kiosk_new_file(&s, 0, 300.0);
    kiosk_input(&s, 305.0);
    orbit_drag(&s.manual_view, 300, 40); /* a big turn: -120 deg yaw, 16 pitch */
    orbit_wheel(&s.manual_view, 5);
    for (t = 305.0; t < 305.0 + 2.9; t += dt) {
        if (t > 306.0 && t < 306.0 + dt) kiosk_input(&s, t); /* still there at 306 */
        CHECK(!kiosk_update(&s, t, &v), "advanced during manual mode at %g", t);
        CHECK(s.manual && v.pitch_deg == s.manual_view.pitch_deg, "manual view not shown");
    }
    /* the last input was at ~306: manual until ~309, then eases back */
    CHECK(!kiosk_update(&s, 308.9, &v) && s.manual, "left manual mode early");
    prev = v;
    big = 0;
    for (t = 308.9 + dt; t < 316.0; t += dt) {
        CHECK(!kiosk_update(&s, t, &v), "advanced before a fresh dwell at %g", t);
        if (view_step(&v, &prev) > big)
            big = view_step(&v, &prev);
        prev = v;
    }
    CHECK(!s.manual, "did not return to auto mode");
    CHECK(big < 3.0, "jump of %g when returning to auto", big);
    CHECK(fabs(v.pitch_deg) < 1e-9 && fabs(v.zoom - 1) < 1e-9, "ease did not finish");
    CHECK(kiosk_update(&s, 306.0 + 3 + 10 + 0.05, &v), "no fresh dwell after idle");

    /* next file by name, with wrap-around and a vanished current file */
    CHECK(kiosk_next_index(names, 3, NULL) == 0, "first");
    CHECK(kiosk_next_index(names, 3, "a.vdi") == 1, "after a");
    CHECK(kiosk_next_index(names, 3, "c.vdi") == 2, "after vanished c");
    CHECK(kiosk_next_index(names, 3, "d.vdi") == 0, "wrap");
    CHECK(kiosk_next_index(names, 0, "d.vdi") == -1, "empty");

    if (failures)
        return 1;
    printf("kiosk_state: all checks passed\n");
    return 0;
}
