/* fuzz_volume.c — libFuzzer target for the volume readers (#16): each
 * input is written to a file in a private folder and read as NRRD (as
 * IN.nrrd, whose detached `data file:` can only name files of that empty
 * folder) and as NIfTI-1 or -2 (IN.nii, gzip or not). Whatever loads must hold
 * finite voxels within its range. Limits are lowered so that no input can
 * ask for more memory than a fuzzing job has. Seeds: fuzz/seeds/. */
#define _XOPEN_SOURCE 700 /* mkdtemp */
#include "vdi_encoder.h"

#include <math.h>
#include <unistd.h>

#define VDI_REPLAY_SUFFIXES { ".nrrd", ".nhdr", ".nii", ".gz" }
#define VDI_REPLAY_DIRS { "fuzz/seeds", "tests/crashers" }
#include "replay.h"

#define FUZZ_CHECK(c) do { if (!(c)) { fprintf(stderr, "check failed: %s\n", #c); abort(); } } while (0)

static char folder[64];

static void check_volume(const vdi_volume *v)
{
    uint64_t i, n = (uint64_t)v->dim[0] * v->dim[1] * v->dim[2];
    FUZZ_CHECK(n > 0 && v->data != NULL);
    for (i = 0; i < 3; i++)
        FUZZ_CHECK(v->spacing[i] > 0.0 && isfinite(v->spacing[i]));
    for (i = 0; i < n; i++)
        FUZZ_CHECK(isfinite(v->data[i]) && v->data[i] >= v->vmin && v->data[i] <= v->vmax);
}

static void try_read(const char *name, const uint8_t *data, size_t size, int nifti)
{
    char path[128];
    FILE *f;
    vdi_volume_limits lim;
    vdi_volume *v = NULL;
    vdi_enc_error err;
    vdi_enc_result r;
    snprintf(path, sizeof path, "%s/%s", folder, name);
    f = fopen(path, "wb");
    if (!f)
        return;
    if (size && fwrite(data, 1, size, f) != size) {
        fclose(f);
        return;
    }
    fclose(f);
    memset(&lim, 0, sizeof lim);
    lim.max_dim = 256;
    lim.max_voxels = 1u << 20;
    lim.max_header = 1u << 16;
    r = nifti ? vdi_volume_read_nifti(path, &lim, &v, &err)
              : vdi_volume_read_nrrd(path, &lim, &v, &err);
    FUZZ_CHECK((r == VDI_ENC_OK) == (v != NULL));
    FUZZ_CHECK(r == VDI_ENC_OK || (err.code == (int)r && err.message[0] != '\0'));
    if (v)
        check_volume(v);
    vdi_volume_destroy(v);
    remove(path);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (!folder[0]) {
        char t[] = "/tmp/vdi_fuzz_volume_XXXXXX";
        if (!mkdtemp(t))
            abort();
        snprintf(folder, sizeof folder, "%s", t);
    }
    try_read("in.nrrd", data, size, 0);
    try_read("in.nii", data, size, 1);
    return 0;
}
