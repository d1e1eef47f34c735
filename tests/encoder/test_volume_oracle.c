/* test_volume_oracle.c — the readers on files that neither vdi nor its
 * tests wrote (#17 item 9): Teem's `unu` (Debian teem-apps: teem-unu)
 * converts one volume into every NRRD type, encoding and byte order,
 * detached headers, LIST data files, line and byte skips, an inserted
 * axis, and flips and permutations of the axes with their space
 * directions; each must read back voxel for voxel as the original, in
 * world order. nifti_clib's `nifti_tool` (nifti-bin) rewrites a NIfTI file
 * (.nii.gz, .hdr/.img pair, an sform that flips and permutes), and its
 * -disp_ci, nifti_clib reading the voxels, is the oracle of the values;
 * the templates of mricron-data, where installed, are compared with it
 * too. Exit 77 when neither tool is installed. */
#include "vdi_encoder.h"

#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "files.h"

static const char *unu;

static int have(const char *tool)
{
    char cmd[128];
    snprintf(cmd, sizeof cmd, "command -v %s >/dev/null 2>&1", tool);
    return system(cmd) == 0;
}

/* Runs a shell command in the test folder; 1 on success. */
static int sh(const char *fmt, ...)
{
    char cmd[4096];
    int n;
    va_list ap;
    n = snprintf(cmd, sizeof cmd, "cd '%s' && ", dir);
    va_start(ap, fmt);
    vsnprintf(cmd + n, sizeof cmd - (size_t)n, fmt, ap);
    va_end(ap);
    if (system(cmd) != 0) {
        CHECK(0, "command failed: %s", cmd);
        return 0;
    }
    return 1;
}

/* Same size, spacing and voxels. */
static void same(const vdi_volume *a, const char *name)
{
    vdi_volume *b = load(path(name), VDI_ENC_OK, "");
    uint64_t i, n;
    int k;
    if (!a || !b) {
        vdi_volume_destroy(b);
        return;
    }
    for (k = 0; k < 3; k++) {
        CHECK(a->dim[k] == b->dim[k], "%s: size %d is %u, want %u", name, k, b->dim[k],
              a->dim[k]);
        CHECK(fabs(a->spacing[k] - b->spacing[k]) < 1e-9, "%s: spacing %d is %g, want %g",
              name, k, b->spacing[k], a->spacing[k]);
    }
    if (a->dim[0] == b->dim[0] && a->dim[1] == b->dim[1] && a->dim[2] == b->dim[2]) {
        n = (uint64_t)a->dim[0] * a->dim[1] * a->dim[2];
        for (i = 0; i < n; i++)
            if (a->data[i] != b->data[i]) {
                CHECK(0, "%s: voxel %llu is %g, want %g", name, (unsigned long long)i,
                      b->data[i], a->data[i]);
                break;
            }
    }
    vdi_volume_destroy(b);
}

static void nrrd_oracle(void)
{
    static const char *const types[] = { "'signed char'", "uchar", "short", "ushort", "int", "uint",
                                         "longlong", "ulonglong", "float", "double" };
    static const char *const encodings[] = { "raw", "gzip", "bzip2", "ascii", "hex" };
    unsigned char src[5 * 4 * 3 * 2];
    vdi_volume *base;
    size_t t, e, i;
    int big;
    FILE *f;

    /* 5 x 4 x 3 values 0, 1, ... as little-endian int16 (exact in every type). */
    for (i = 0; i < 60; i++) {
        src[2 * i] = (unsigned char)i;
        src[2 * i + 1] = 0;
    }
    f = fopen(path("src.raw"), "wb");
    if (!f || fwrite(src, 1, 120, f) != 120 || fclose(f) != 0) {
        CHECK(0, "cannot write src.raw");
        return;
    }
    if (!sh("%s make -i src.raw -t short -s 5 4 3 -e raw -en little -spc LPS "
            "-dirs '(0.5,0,0) (0,2,0) (0,0,3)' -o base.nrrd", unu))
        return;
    base = load(path("base.nrrd"), VDI_ENC_OK, "");
    if (!base)
        return;
    for (i = 0; i < 60; i++)
        if (base->data[i] != (float)i) {
            CHECK(0, "base voxel %zu is %g", i, base->data[i]);
            break;
        }
    CHECK(base->spacing[0] == 0.5 && base->spacing[1] == 2.0 && base->spacing[2] == 3.0,
          "base spacing");

    /* Every type x encoding x byte order, attached and detached. */
    for (t = 0; t < sizeof types / sizeof types[0]; t++)
        for (e = 0; e < sizeof encodings / sizeof encodings[0]; e++)
            for (big = 0; big < 2; big++) {
                char name[64];
                /* unu save -e ascii -en big swaps the bytes of the values in
                 * memory and prints those: the file holds other numbers */
                if (big && strcmp(encodings[e], "ascii") == 0)
                    continue;
                snprintf(name, sizeof name, "u_%zu_%s_%d.%s", t, encodings[e], big,
                         (t + e) % 2 ? "nhdr" : "nrrd");
                if (sh("%s convert -t %s -i base.nrrd | %s save -f nrrd -e %s -en %s -o %s",
                       unu, types[t], unu, encodings[e], big ? "big" : "little", name))
                    same(base, name);
            }

    /* Flips and permutations carry their space directions along: the
     * volume in world order is the original. */
    if (sh("%s flip -a 0 -i base.nrrd -o flip0.nrrd", unu))
        same(base, "flip0.nrrd");
    if (sh("%s flip -a 1 -i base.nrrd | %s flip -a 2 -o flip12.nrrd", unu, unu))
        same(base, "flip12.nrrd");
    if (sh("%s permute -p 2 0 1 -i base.nrrd -o perm.nrrd", unu))
        same(base, "perm.nrrd");
    if (sh("%s permute -p 1 2 0 -i base.nrrd | %s flip -a 1 | %s save -f nrrd -e gzip "
           "-o permflip.nhdr", unu, unu, unu))
        same(base, "permflip.nhdr");
    /* A singleton axis, first or last; a vector axis is refused. */
    if (sh("%s axinsert -a 0 -i base.nrrd -o ax0.nrrd", unu))
        same(base, "ax0.nrrd");
    if (sh("%s axinsert -a 3 -i base.nrrd -o ax3.nrrd", unu))
        same(base, "ax3.nrrd");
    if (sh("%s join -a 0 -incr -i base.nrrd base.nrrd base.nrrd -o vec.nrrd", unu))
        load(path("vec.nrrd"), VDI_ENC_ERR_UNSUPPORTED, "");
    /* An oblique orientation is refused, naming the field. */
    if (sh("%s make -i src.raw -t short -s 5 4 3 -e raw -en little -spc RAS "
           "-dirs '(0.5,0,0) (0,1.2,1.6) (0,0,3)' -o obl.nrrd", unu))
        load(path("obl.nrrd"), VDI_ENC_ERR_UNSUPPORTED, "space directions");
    /* Line and byte skips, and a LIST of data files, by unu make -h. */
    f = fopen(path("skip.raw"), "wb");
    if (f) {
        fputs("first line\nsecond line\nabc", f);
        fwrite(src, 1, 120, f);
        fclose(f);
    }
    if (sh("%s make -h -i skip.raw -t short -s 5 4 3 -e raw -en little -ls 2 -bs 3 "
           "-spc LPS -dirs '(0.5,0,0) (0,2,0) (0,0,3)' -o skip.nhdr", unu))
        same(base, "skip.nhdr");
    for (i = 0; i < 3; i++) {
        char name[32];
        snprintf(name, sizeof name, "slice%zu.raw", i);
        f = fopen(path(name), "wb");
        if (f) {
            fwrite(src + 40 * i, 1, 40, f);
            fclose(f);
        }
    }
    if (sh("%s make -h -i slice0.raw slice1.raw slice2.raw -t short -s 5 4 3 -e raw "
           "-en little -spc LPS -dirs '(0.5,0,0) (0,2,0) (0,0,3)' -o list.nhdr", unu) &&
        sh("grep -q 'data file: LIST' list.nhdr"))
        same(base, "list.nhdr");
    vdi_volume_destroy(base);
}

/* nifti_tool -disp_ci: every voxel, as nifti_clib reads it, in stored
 * order (x fastest); n of them into out. */
static int nifti_values(const char *name, float *out, size_t n)
{
    char cmd[1024], word[64];
    size_t k = 0;
    FILE *p;
    snprintf(cmd, sizeof cmd, "nifti_tool -quiet -disp_ci -1 -1 -1 -1 -1 -1 -1 -infiles '%s'",
             name[0] == '/' ? name : path(name));
    p = popen(cmd, "r");
    if (!p)
        return 0;
    while (k < n && fscanf(p, "%63s", word) == 1)
        out[k++] = (float)strtod(word, NULL);
    while (fscanf(p, "%63s", word) == 1)
        k++;
    return pclose(p) == 0 && k == n;
}

/* Our volume of `name` against nifti_clib's stored voxels with stored
 * axis i along world axis ax[i], flipped where fl[i]; slope/inter applied. */
static void nifti_compare(const char *name, const int ax[3], const int fl[3], double slope,
                          double inter)
{
    vdi_volume *v = NULL;
    vdi_enc_error e;
    uint32_t sd[3], nd[3], c[3];
    float *ref;
    size_t n;
    int i, bad = 0;
    const char *full = name[0] == '/' ? name : path(name);
    if (vdi_volume_load(full, NULL, &v, &e) != VDI_ENC_OK) {
        CHECK(0, "%s: %s", name, e.message);
        return;
    }
    for (i = 0; i < 3; i++)
        nd[i] = v->dim[i];
    for (i = 0; i < 3; i++)
        sd[i] = nd[ax[i]];
    n = (size_t)nd[0] * nd[1] * nd[2];
    ref = (float *)malloc(n * sizeof *ref);
    if (!ref || !nifti_values(full, ref, n)) {
        CHECK(0, "%s: nifti_tool -disp_ci did not give %zu values", name, n);
        free(ref);
        vdi_volume_destroy(v);
        return;
    }
    for (c[2] = 0; c[2] < sd[2] && !bad; c[2]++)
        for (c[1] = 0; c[1] < sd[1] && !bad; c[1]++)
            for (c[0] = 0; c[0] < sd[0] && !bad; c[0]++) {
                uint32_t w[3];
                size_t si = ((size_t)c[2] * sd[1] + c[1]) * sd[0] + c[0];
                float want = (float)(slope != 0.0 ? ref[si] * slope + inter : ref[si]);
                for (i = 0; i < 3; i++)
                    w[ax[i]] = fl[i] ? sd[i] - 1 - c[i] : c[i];
                if (v->data[((size_t)w[2] * nd[1] + w[1]) * nd[0] + w[0]] != want) {
                    CHECK(0, "%s: stored voxel (%u,%u,%u) = %g (nifti_clib), ours %g", name,
                          c[0], c[1], c[2], want,
                          v->data[((size_t)w[2] * nd[1] + w[1]) * nd[0] + w[0]]);
                    bad = 1;
                }
            }
    free(ref);
    vdi_volume_destroy(v);
}

static void nifti_oracle(void)
{
    static const int id[3] = { 0, 1, 2 }, no[3] = { 0, 0, 0 };
    /* A NIfTI-1 of int16 values written by nifti_tool, then its data set
     * from a raw file through -copy_im? nifti_tool has no data input: the
     * .img of a pair it writes is replaced by our bytes, and every file
     * after that is nifti_tool's rewrite. */
    unsigned char img[4 * 3 * 2 * 2];
    FILE *f;
    size_t i;
    if (!sh("nifti_tool -make_im -prefix pair0.hdr -new_dims 3 4 3 2 0 0 0 0 "
            "-new_datatype 4 >/dev/null"))
        return;
    for (i = 0; i < 24; i++) {
        int v = (int)(i * 37) - 300;
        img[2 * i] = (unsigned char)(v & 0xff);
        img[2 * i + 1] = (unsigned char)((unsigned)v >> 8);
    }
    f = fopen(path("pair0.img"), "wb");
    if (!f || fwrite(img, 1, sizeof img, f) != sizeof img || fclose(f) != 0) {
        CHECK(0, "cannot write pair0.img");
        return;
    }
    nifti_compare("pair0.hdr", id, no, 0, 0);
    if (sh("nifti_tool -copy_im -prefix one.nii.gz -infiles pair0.hdr >/dev/null"))
        nifti_compare("one.nii.gz", id, no, 0, 0);
    if (sh("nifti_tool -copy_im -prefix one.nii -infiles one.nii.gz >/dev/null"))
        nifti_compare("one.nii", id, no, 0, 0);
    /* scl: DICOM CT's rescale makes Hounsfield units */
    if (sh("nifti_tool -mod_hdr -mod_field scl_slope 1 -mod_field scl_inter -1024 "
           "-prefix hu.nii -infiles one.nii >/dev/null")) {
        vdi_volume *v = load(path("hu.nii"), VDI_ENC_OK, "");
        CHECK(v && v->hu == 1, "scl_inter -1024: HU");
        vdi_volume_destroy(v);
        nifti_compare("hu.nii", id, no, 1, -1024);
    }
    /* sform: i along -y, j along +z, k along -x */
    if (sh("nifti_tool -mod_hdr -mod_field sform_code 1 -mod_field srow_x '0 0 -2 0' "
           "-mod_field srow_y '-0.5 0 0 0' -mod_field srow_z '0 0.75 0 0' "
           "-prefix sform.nii -infiles one.nii >/dev/null")) {
        static const int ax[3] = { 1, 2, 0 }, fl[3] = { 1, 0, 1 };
        nifti_compare("sform.nii", ax, fl, 0, 0);
    }
    if (sh("nifti_tool -mod_hdr -mod_field sform_code 1 -mod_field srow_x '0.5 0.1 0 0' "
           "-mod_field srow_y '0 0.75 0 0' -mod_field srow_z '0 0 2 0' -prefix sobl.nii -infiles one.nii >/dev/null"))
        load(path("sobl.nii"), VDI_ENC_ERR_UNSUPPORTED, "srow");
    /* the real templates of mricron-data, where installed */
    {
        static const char *const real[] = {
            "/usr/share/mricron/templates/ch2bet.nii.gz",
            "/usr/share/mricron/templates/inia19-t1-brain.nii.gz",
        };
        for (i = 0; i < sizeof real / sizeof real[0]; i++) {
            if (access(real[i], R_OK) != 0) {
                printf("%s absent (package mricron-data): not compared\n", real[i]);
                continue;
            }
            /* both are axis-aligned, +x +y +z (sform_code 4 and 1) */
            nifti_compare(real[i], id, no, 0, 0);
        }
    }
}

int main(void)
{
    int nt = have("nifti_tool");
    unu = have("unu") ? "unu" : have("teem-unu") ? "teem-unu" : NULL;
    if (!unu && !nt) {
        printf("neither unu/teem-unu (teem-apps) nor nifti_tool (nifti-bin) installed\n");
        return 77;
    }
    if (!files_open("vdi_test_volume_oracle"))
        return 1;
    if (unu)
        nrrd_oracle();
    else
        printf("unu absent (teem-apps): the NRRD part is not run\n");
    if (nt)
        nifti_oracle();
    else
        printf("nifti_tool absent (nifti-bin): the NIfTI part is not run\n");
    files_close();
    if (failures) {
        fprintf(stderr, "%d check(s) failed\n", failures);
        return 1;
    }
    printf("volume oracle: all checks passed\n");
    return 0;
}
