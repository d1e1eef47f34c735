/* tf.c — 1D RGBA transfer functions: presets, the text format of
 * vdi_encoder.h and evaluation. Opacity is per voxel length (Eq. 2 turns it
 * into a sample's opacity; see raycast.c). */
#include "internal.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Presets on values normalised to [0, 1] over the volume's min ... max.
 * The text format itself, so that every preset is also an example file.
 * The CT presets also have a form in Hounsfield units (`hu`), used for a
 * volume whose file says its values are HU (vdi_volume.hu): air -1000,
 * fat about -100, soft tissue 20 ... 80, bone 300 ... 1900. */
static const struct {
    const char *name;
    const char *text;
    const char *hu;
} presets[] = {
    /* CT bone: air and soft tissue clear, a warm ramp into bone. */
    { "ct-bone",
      "0.00 0 0 0 0\n"
      "0.40 0.60 0.45 0.35 0\n"
      "0.50 0.90 0.80 0.70 0.20\n"
      "0.70 1.00 0.97 0.90 0.60\n"
      "1.00 1.00 1.00 1.00 0.80\n",
      /* soft tissue (< 150 HU) clear, the ramp over cancellous into
       * cortical bone */
      "units data\n"
      "-1000 0 0 0 0\n"
      "150 0.60 0.45 0.35 0\n"
      "300 0.90 0.80 0.70 0.20\n"
      "700 1.00 0.97 0.90 0.60\n"
      "1500 1.00 1.00 1.00 0.80\n" },
    /* CT soft tissue: faint reddish skin and muscle, white bone. */
    { "ct-soft",
      "0.00 0 0 0 0\n"
      "0.10 0.80 0.40 0.30 0\n"
      "0.25 0.85 0.45 0.35 0.015\n"
      "0.35 0.90 0.60 0.50 0.03\n"
      "0.45 0.95 0.90 0.80 0.25\n"
      "1.00 1.00 1.00 1.00 0.60\n",
      /* air clear, fat faint, muscle and organs reddish, bone white */
      "units data\n"
      "-1000 0 0 0 0\n"
      "-500 0.80 0.40 0.30 0\n"
      "-100 0.85 0.45 0.35 0.015\n"
      "40 0.90 0.60 0.50 0.03\n"
      "300 0.95 0.90 0.80 0.25\n"
      "1500 1.00 1.00 1.00 0.60\n" },
    /* MRI: a grey ramp that leaves the background clear. */
    { "mri",
      "0.00 0 0 0 0\n"
      "0.15 0.30 0.30 0.35 0\n"
      "0.40 0.70 0.70 0.75 0.03\n"
      "1.00 1.00 1.00 1.00 0.20\n", NULL },
    /* Shepp-Logan (vdi_volume_phantom: brain 0.2, lesions 0.3, skull 1). */
    { "phantom",
      "0.00 0 0 0 0\n"
      "0.12 0.20 0.30 0.80 0\n"
      "0.20 0.30 0.45 0.90 0.010\n"
      "0.26 0.90 0.40 0.20 0.030\n"
      "0.30 1.00 0.50 0.20 0.200\n"
      "0.40 1.00 0.50 0.20 0.200\n"
      "0.50 0.90 0.90 0.85 0\n"
      "0.90 0.95 0.95 0.90 0.050\n"
      "1.00 1.00 1.00 0.95 0.080\n", NULL },
    /* Marschner-Lobb: a band around the 0.5 isosurface. */
    { "ml",
      "0.00 0 0 0 0\n"
      "0.40 0.20 0.40 1.00 0\n"
      "0.50 1.00 0.90 0.30 0.25\n"
      "0.60 1.00 0.30 0.10 0\n"
      "1.00 0 0 0 0\n", NULL },
};

vdi_enc_result vdi_tf_parse(const char *text, const char *name, vdi_tf *tf,
                            vdi_enc_error *err)
{
    const char *p = text;
    int line = 0;
    if (!text || !tf)
        return vdi__enc_fail(err, VDI_ENC_ERR_ARG, "transfer function: no text");
    if (!name)
        name = "transfer function";
    memset(tf, 0, sizeof *tf);
    snprintf(tf->name, sizeof tf->name, "%s", name);
    while (*p) {
        char buf[512], *s, *e;
        size_t n = strcspn(p, "\n");
        double v[5];
        int i;
        line++;
        if (n >= sizeof buf)
            return vdi__enc_fail(err, VDI_ENC_ERR_TF, "%s:%d: line too long", name, line);
        memcpy(buf, p, n);
        buf[n] = '\0';
        p += n + (p[n] == '\n');
        if ((s = strchr(buf, '#')) != NULL)
            *s = '\0';
        s = buf;
        while (isspace((unsigned char)*s))
            s++;
        if (!*s)
            continue;
        if (strncmp(s, "units", 5) == 0 && isspace((unsigned char)s[5])) {
            s += 5;
            while (isspace((unsigned char)*s))
                s++;
            e = s + strlen(s);
            while (e > s && isspace((unsigned char)e[-1]))
                *--e = '\0';
            if (strcmp(s, "normalized") == 0 || strcmp(s, "normalised") == 0)
                tf->data_units = 0;
            else if (strcmp(s, "data") == 0)
                tf->data_units = 1;
            else
                return vdi__enc_fail(err, VDI_ENC_ERR_TF,
                                     "%s:%d: units must be 'normalized' or 'data'", name, line);
            continue;
        }
        for (i = 0; i < 5; i++) {
            errno = 0;
            v[i] = strtod(s, &e);
            if (e == s || errno == ERANGE || !isfinite(v[i]))
                return vdi__enc_fail(err, VDI_ENC_ERR_TF,
                                     "%s:%d: want VALUE R G B OPACITY", name, line);
            s = e;
        }
        while (isspace((unsigned char)*s))
            s++;
        if (*s)
            return vdi__enc_fail(err, VDI_ENC_ERR_TF, "%s:%d: extra text '%.20s'", name,
                                 line, s);
        for (i = 1; i < 5; i++)
            if (v[i] < 0.0 || v[i] > 1.0)
                return vdi__enc_fail(err, VDI_ENC_ERR_TF,
                                     "%s:%d: colour and opacity must be in [0, 1]", name, line);
        if (tf->count > 0 && v[0] <= tf->points[tf->count - 1].value)
            return vdi__enc_fail(err, VDI_ENC_ERR_TF,
                                 "%s:%d: values must increase", name, line);
        if (tf->count == VDI_TF_MAX_POINTS)
            return vdi__enc_fail(err, VDI_ENC_ERR_TF, "%s:%d: more than %d points", name,
                                 line, VDI_TF_MAX_POINTS);
        tf->points[tf->count].value = v[0];
        tf->points[tf->count].r = (float)v[1];
        tf->points[tf->count].g = (float)v[2];
        tf->points[tf->count].b = (float)v[3];
        tf->points[tf->count].opacity = (float)v[4];
        tf->count++;
    }
    if (tf->count == 0)
        return vdi__enc_fail(err, VDI_ENC_ERR_TF, "%s: no control points", name);
    return VDI_ENC_OK;
}

vdi_enc_result vdi_tf_preset(const char *name, vdi_tf *tf)
{
    return vdi_tf_preset_for(name, NULL, tf);
}

vdi_enc_result vdi_tf_preset_for(const char *name, const vdi_volume *vol, vdi_tf *tf)
{
    size_t i;
    if (!name || !tf)
        return VDI_ENC_ERR_ARG;
    for (i = 0; i < sizeof presets / sizeof presets[0]; i++)
        if (strcmp(name, presets[i].name) == 0) {
            if (vol && vol->hu && presets[i].hu) {
                char label[64];
                snprintf(label, sizeof label, "%s (HU)", presets[i].name);
                return vdi_tf_parse(presets[i].hu, label, tf, NULL);
            }
            return vdi_tf_parse(presets[i].text, presets[i].name, tf, NULL);
        }
    return VDI_ENC_ERR_ARG;
}

vdi_enc_result vdi_tf_load(const char *path, vdi_tf *tf, vdi_enc_error *err)
{
    char buf[65536];
    size_t n;
    FILE *f;
    if (!path || !tf)
        return vdi__enc_fail(err, VDI_ENC_ERR_ARG, "transfer function: no path");
    f = fopen(path, "rb");
    if (!f)
        return vdi__enc_fail(err, VDI_ENC_ERR_IO, "%s: cannot open", path);
    n = fread(buf, 1, sizeof buf, f);
    if (ferror(f) || n == sizeof buf) {
        fclose(f);
        return vdi__enc_fail(err, n == sizeof buf ? VDI_ENC_ERR_TF : VDI_ENC_ERR_IO,
                             "%s: %s", path,
                             n == sizeof buf ? "longer than 64 KiB" : "read error");
    }
    fclose(f);
    buf[n] = '\0';
    if (memchr(buf, '\0', n))
        return vdi__enc_fail(err, VDI_ENC_ERR_TF, "%s: not a text file", path);
    return vdi_tf_parse(buf, path, tf, err);
}

vdi_enc_result vdi_tf_resolve(const char *name_or_path, vdi_tf *tf, vdi_enc_error *err)
{
    return vdi_tf_resolve_for(name_or_path, NULL, tf, err);
}

vdi_enc_result vdi_tf_resolve_for(const char *name_or_path, const vdi_volume *vol,
                                  vdi_tf *tf, vdi_enc_error *err)
{
    if (!name_or_path || !tf)
        return vdi__enc_fail(err, VDI_ENC_ERR_ARG, "transfer function: none given");
    if (vdi_tf_preset_for(name_or_path, vol, tf) == VDI_ENC_OK)
        return VDI_ENC_OK;
    return vdi_tf_load(name_or_path, tf, err);
}

void vdi_tf_eval(const vdi_tf *tf, double value, double vmin, double vmax,
                 float rgba[4])
{
    const vdi_tf_point *p = tf->points;
    double x = value, w;
    uint32_t lo = 0, hi;
    if (tf->count == 0) {
        rgba[0] = rgba[1] = rgba[2] = rgba[3] = 0.0f;
        return;
    }
    if (!tf->data_units)
        x = vmax > vmin ? (value - vmin) / (vmax - vmin) : 0.0;
    if (x <= p[0].value || tf->count == 1) {
        rgba[0] = p[0].r; rgba[1] = p[0].g; rgba[2] = p[0].b; rgba[3] = p[0].opacity;
        return;
    }
    hi = tf->count - 1;
    if (x >= p[hi].value) {
        rgba[0] = p[hi].r; rgba[1] = p[hi].g; rgba[2] = p[hi].b; rgba[3] = p[hi].opacity;
        return;
    }
    while (hi - lo > 1) {   /* p[lo].value < x < p[hi].value */
        uint32_t mid = (lo + hi) / 2;
        if (p[mid].value <= x)
            lo = mid;
        else
            hi = mid;
    }
    w = (x - p[lo].value) / (p[hi].value - p[lo].value);
    rgba[0] = (float)(p[lo].r + w * (p[hi].r - p[lo].r));
    rgba[1] = (float)(p[lo].g + w * (p[hi].g - p[lo].g));
    rgba[2] = (float)(p[lo].b + w * (p[hi].b - p[lo].b));
    rgba[3] = (float)(p[lo].opacity + w * (p[hi].opacity - p[lo].opacity));
}
