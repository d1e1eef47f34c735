/* scene.c — one .vdi in the GLES2 runtime (scene.h). */
#include <GLES2/gl2.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "scene.h"

/* A .vdi larger than this is refused before it is read: the runtime's own
 * limits (vdi_limits) apply to what is inside, this bounds the read. */
#define SCENE_MAX_FILE_BYTES ((long)1 << 30)

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

static unsigned char *read_file(const char *path, size_t *size, const char **why)
{
    FILE *f = fopen(path, "rb");
    unsigned char *data = NULL;
    long n;
    *why = "cannot open";
    if (!f)
        return NULL;
    *why = "cannot read";
    if (fseek(f, 0, SEEK_END) == 0 && (n = ftell(f)) >= 0 && fseek(f, 0, SEEK_SET) == 0) {
        if (n > SCENE_MAX_FILE_BYTES)
            *why = "larger than 1 GiB";
        else if ((data = malloc(n > 0 ? (size_t)n : 1)) != NULL &&
                 fread(data, 1, (size_t)n, f) == (size_t)n)
            *size = (size_t)n;
        else {
            free(data);
            data = NULL;
        }
    }
    fclose(f);
    return data;
}

int scene_load_memory(scene *s, const char *name, const void *data, size_t size,
                      const vdi_gles2_options *opt, char *err, size_t errlen)
{
    vdi_gles2_stats st;
    vdi_reader *rd;
    vdi_error e;
    vdi_gles2_result gr;
    vdi_result vr;
    double t0 = now_ms();

    memset(s, 0, sizeof *s);
    memset(&e, 0, sizeof e);
    if ((vr = vdi_reader_open(data, size, NULL, &rd, &e)) != VDI_OK) {
        snprintf(err, errlen, "%s: %s%s%s", name, e.rule[0] ? e.rule : "",
                 e.rule[0] ? " " : "", e.message[0] ? e.message : vdi_result_string(vr));
        return -1;
    }
    s->h = *vdi_reader_header(rd);
    vdi_reader_close(rd);

    gr = vdi_gles2_create_from_memory(data, size, NULL, opt, &s->r, &e);
    if (gr != VDI_GLES2_OK) {
        s->result = gr;
        if (gr == VDI_GLES2_ERR_FORMAT)
            snprintf(err, errlen, "%s: %s%s%s", name, e.rule[0] ? e.rule : "",
                     e.rule[0] ? " " : "",
                     e.message[0] ? e.message : vdi_gles2_result_string(gr));
        else
            snprintf(err, errlen, "%s: %s", name, vdi_gles2_result_string(gr));
        s->r = NULL;
        return -1;
    }
    if (vdi_gles2_get_stats(s->r, &st) == VDI_GLES2_OK)
        s->supersegments = st.supersegments;
    s->load_ms = now_ms() - t0;
    return 0;
}

int scene_load(scene *s, const char *path, vdi_gles2_get_proc_fn get_proc,
               void *get_proc_user, char *err, size_t errlen)
{
    vdi_gles2_options opt;
    const char *why;
    size_t size = 0;
    unsigned char *data;
    double t0 = now_ms();
    int rc;

    memset(s, 0, sizeof *s);
    if (!(data = read_file(path, &size, &why))) {
        snprintf(err, errlen, "%s: %s", path, why);
        return -1;
    }
    memset(&opt, 0, sizeof opt);
    opt.get_proc_address = get_proc;
    opt.get_proc_user = get_proc_user;
    rc = scene_load_memory(s, path, data, size, &opt, err, errlen);
    free(data);
    if (rc == 0)
        s->load_ms = now_ms() - t0;
    return rc;
}

int scene_draw(scene *s, const orbit_view *o, uint32_t width, uint32_t height,
               char *err, size_t errlen)
{
    double view[16], proj[16];
    vdi_gles2_result gr;

    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, (GLsizei)width, (GLsizei)height);
    glClearColor(0, 0, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    if (!s->r || width == 0 || height == 0)
        return 0;
    orbit_matrices(&s->h, o, width, height, view, proj);
    gr = vdi_gles2_set_view(s->r, view, proj, 0, 0, width, height);
    if (gr == VDI_GLES2_OK)
        gr = vdi_gles2_draw(s->r);
    if (gr != VDI_GLES2_OK) {
        s->result = gr;
        snprintf(err, errlen, "draw: %s", vdi_gles2_result_string(gr));
        return -1;
    }
    return 0;
}

void scene_free(scene *s)
{
    if (s->r)
        vdi_gles2_destroy(s->r);
    memset(s, 0, sizeof *s);
}
