/* cmd_merge.c — `vdi merge A.vdi B.vdi… -o OUT.vdi [--json]`
 * (../shared/CLI.md): partial VDIs of disjoint bricks of one volume, made
 * with one camera (`vdi encode --brick`), into one VDI (spec §15). The
 * merge is the encoder library's (vdi_merge_images), the one vdi-mpi runs
 * per tile. Every input is read and validated, every pair checked, and the
 * output written through a temporary file only when all of it succeeded. */
#include "cli.h"
#include "vdi_encoder.h"

#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static void usage(FILE *f)
{
    fprintf(f,
            "usage: vdi merge A.vdi B.vdi... -o OUT.vdi [--json]\n\n"
            "Merges partial VDIs of disjoint bricks of one volume made with one camera\n"
            "(vdi encode --brick X0,Y0,Z0,X1,Y1,Z1) into one VDI: per pixel the lists\n"
            "interleave by depth, pieces that touch at a brick face merge again by Eq. 5,\n"
            "what lies behind early ray termination is dropped (spec §15). The same\n"
            "bytes in any input order. The bricks must cover the volume.\n"
            "  --json   width, height, lists, nonempty_lists, supersegments, bytes,\n"
            "           bricks, ms (the merge alone), write_ms\n");
}

/* Two lines at most (../shared/CLI.md): the error and where the usage is. */
static int usage_error(const char *fmt, const char *arg)
{
    cli_error(CLI_USAGE, "merge", fmt, arg);
    fprintf(stderr, "usage: vdi merge A.vdi B.vdi... -o OUT.vdi [--json] (vdi merge --help)\n");
    return CLI_USAGE;
}

/* Reads and validates one input; prints the error and returns CLI_FAIL. */
static int read_input(const char *path, vdi_image **img)
{
    vdi_error err;
    vdi_result r = vdi_read_path(path, NULL, img, &err);
    if (r == VDI_OK && (r = vdi_validate(*img, &err)) != VDI_OK) {
        vdi_image_destroy(*img);
        *img = NULL;
    }
    if (r != VDI_OK)
        return cli_error(CLI_FAIL, "merge", "%s: %s%s%s", path, err.rule[0] ? err.rule : "",
                         err.rule[0] ? " " : "",
                         err.message[0] ? err.message : vdi_result_string(r));
    return CLI_OK;
}

int cmd_merge(int argc, char **argv)
{
    const char *out = NULL, **names;
    vdi_image **in, *img = NULL;
    vdi_enc_error ee;
    vdi_error fe;
    int i, n = 0, json = 0, rc = CLI_FAIL;
    double t0, ms, write_ms;
    uint64_t p, nonempty = 0, bytes = 0;
    struct stat st;

    names = (const char **)calloc((size_t)argc, sizeof *names);
    in = (vdi_image **)calloc((size_t)argc, sizeof *in);
    if (!names || !in) {
        free(names);
        free(in);
        return cli_error(CLI_FAIL, "merge", "out of memory");
    }
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            usage(stdout);
            rc = CLI_OK;
            goto done;
        } else if (strcmp(a, "--json") == 0) {
            json = 1;
        } else if (strcmp(a, "-o") == 0) {
            if (!(out = cli_value(argc, argv, &i))) {
                rc = CLI_USAGE;
                goto done;
            }
        } else if (a[0] == '-' && a[1] != '\0') {
            rc = usage_error("unknown flag '%s'", a);
            goto done;
        } else {
            names[n++] = a;
        }
    }
    if (n == 0 || !out) {
        rc = usage_error(n == 0 ? "needs partial VDIs to merge%s" : "needs -o OUT.vdi%s", "");
        goto done;
    }
    for (i = 0; i < n; i++)
        if (read_input(names[i], &in[i]) != CLI_OK)
            goto done;
    t0 = cli_now_ms();
    if (vdi_merge_images((const vdi_image *const *)in, names, (size_t)n, &img, &ee) !=
        VDI_ENC_OK) {
        cli_error(CLI_FAIL, "merge", "%s", ee.message);
        goto done;
    }
    ms = cli_now_ms() - t0;
    t0 = cli_now_ms();
    if (vdi_write_path(img, NULL, out, &fe) != VDI_OK) {
        cli_error(CLI_FAIL, "merge", "%s: %s%s%s", out, fe.rule[0] ? fe.rule : "",
                  fe.rule[0] ? " " : "", fe.message);
        goto done;
    }
    write_ms = cli_now_ms() - t0;
    if (stat(out, &st) == 0)
        bytes = (uint64_t)st.st_size;
    for (p = 0; p < (uint64_t)img->h.width * img->h.height; p++)
        nonempty += img->offsets[p + 1] > img->offsets[p];
    fprintf(json ? stderr : stdout, "%s: %ux%u, %llu supersegments in %llu lists from %d bricks, "
            "%llu bytes; %.1f ms (+%.1f ms write)\n", out, img->h.width, img->h.height,
            (unsigned long long)img->count, (unsigned long long)nonempty, n,
            (unsigned long long)bytes, ms, write_ms);
    if (json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_int(&j, "width", (long long)img->h.width);
        cli_json_int(&j, "height", (long long)img->h.height);
        cli_json_int(&j, "lists", (long long)img->h.width * img->h.height);
        cli_json_int(&j, "nonempty_lists", (long long)nonempty);
        cli_json_int(&j, "supersegments", (long long)img->count);
        cli_json_int(&j, "bytes", (long long)bytes);
        cli_json_int(&j, "bricks", n);
        cli_json_num(&j, "ms", ms);
        cli_json_num(&j, "write_ms", write_ms);
        cli_json_end(&j);
    }
    rc = CLI_OK;
done:
    for (i = 0; i < n; i++)
        vdi_image_destroy(in[i]);
    vdi_image_destroy(img);
    free(in);
    free(names);
    return rc;
}
