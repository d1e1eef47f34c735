/* files.h — the scratch folder of the volume-reader tests (test_readers,
 * test_volume_files, test_volume_oracle): files written into it, read back
 * with an expected result. Header-only; include check.h first. */
#ifndef VDI_TESTS_ENCODER_FILES_H
#define VDI_TESTS_ENCODER_FILES_H

#include "vdi_encoder.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char dir[256];

/* Makes the folder /tmp/NAME.XXXXXX (0: cannot). */
static inline int files_open(const char *name)
{
    snprintf(dir, sizeof dir, "/tmp/%s.XXXXXX", name);
    if (!mkdtemp(dir)) {
        perror("mkdtemp");
        return 0;
    }
    return 1;
}

/* Removes it and what it holds. */
static inline void files_close(void)
{
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd) != 0)
        fprintf(stderr, "could not remove %s\n", dir);
}

/* A name in the folder (eight at once stay valid). */
static inline const char *path(const char *name)
{
    static char buf[8][512];
    static int k;
    k = (k + 1) % 8;
    snprintf(buf[k], sizeof buf[k], "%s/%s", dir, name);
    return buf[k];
}

static inline void write_bytes(const char *p, const char *mode, const void *data, size_t n)
{
    FILE *f = fopen(p, mode);
    if (!f || fwrite(data, 1, n, f) != n) {
        fprintf(stderr, "cannot write %s\n", p);
        exit(1);
    }
    fclose(f);
}

/* vdi_volume_load of input, expecting want; a refusal's message must name
 * field. The volume, or NULL when it was refused. */
static inline vdi_volume *load(const char *input, vdi_enc_result want, const char *field)
{
    vdi_volume *v = NULL;
    vdi_enc_error e;
    vdi_enc_result r;
    memset(&e, 0, sizeof e);
    r = vdi_volume_load(input, NULL, &v, &e);
    CHECK(r == want, "%s: got %d (%s), want %d", input, r, r ? e.message : "", want);
    if (want != VDI_ENC_OK && r != VDI_ENC_OK)
        CHECK(strstr(e.message, field) != NULL, "%s: '%s' does not name '%s'", input,
              e.message, field);
    if (r != VDI_ENC_OK) {
        vdi_volume_destroy(v);
        return NULL;
    }
    return v;
}

#endif
