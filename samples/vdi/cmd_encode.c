/* cmd_encode.c — `vdi encode INPUT -o OUT.vdi [camera] [volume] [--gamma G]
 * [--max-per-list K] [--budget B] [--image GT.png] [--json]` and, through
 * encode_main(), `vdi raycast INPUT -o OUT.png` (../shared/CLI.md).
 * One raycast of the encoder library makes the image and the VDI; `ms` is
 * that call alone (no loading, no writing), the same call for both. */
#include "cli.h"
#include "encode_brick.h"
#include "encode_cli.h"
#include "vdi_encoder.h"
#include "vdi_image.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* Within 0.2 dB of gamma 0 at 10 and 45 degrees on headsq, lidc2 and the
 * Shepp-Logan phantom, with 25-35% fewer bytes than gamma 0.02
 * (tests/encoder/measure_encoder). */
#define DEFAULT_GAMMA 0.05

static void usage(FILE *f, int want_vdi)
{
    if (want_vdi)
        fprintf(f,
                "usage: vdi encode INPUT -o OUT.vdi [camera] [--tf NAME|FILE] [--step S] [--shade]\n"
                "                  [--gamma G] [--max-per-list K] [--cap merge|resegment|smear]\n"
                "                  [--budget B] [--budget-mode global|per-ray]\n"
                "                  [--image GT.png] [--background R,G,B] [--threads N] [--json]\n"
                "                  [--brick X0,Y0,Z0,X1,Y1,Z1] [--range MIN,MAX]\n\n"
                "Raycasts INPUT once and writes the VDI of that view.\n");
    else
        fprintf(f,
                "usage: vdi raycast INPUT -o OUT.png [camera] [--tf NAME|FILE] [--step S]\n"
                "                   [--shade [--light camera|generating]]\n"
                "                   [--background R,G,B] [--threads N] [--json]\n\n"
                "The encoder's raycaster with no VDI output: the ground truth of the view\n"
                "that `vdi render` shows for an encode with the same flags (--orbit included).\n");
    fprintf(f,
            "\nINPUT: FILE.nrrd, FILE.nhdr (every scalar type; raw, gzip, bzip2, ascii, hex),\n"
            "       FILE.nii, FILE.nii.gz, FILE.hdr (NIfTI-1 and -2, every scalar type);\n"
            "       an axis-aligned orientation is reordered into index order, an oblique\n"
            "       one refused;\n"
            "       raw:PATH:WxHxD:TYPE[:SX,SY,SZ] (TYPE u8, i16, u16, f32; little endian),\n"
            "       phantom:shepp-logan[:N] (default 128), phantom:marschner-lobb[:N] (default 64)\n"
            "camera: --size WxH (512x512) --azimuth DEG (30) --elevation DEG (20)\n"
            "        --distance D (2.5, units of the bounding radius) --fov DEG (40) --ortho\n"
            "        --up x|y|z|-x|-y|-z (z) --orbit DEG (0)\n"
            "  --tf NAME|FILE   ct-bone, ct-soft, mri, phantom, ml, or a text file of lines\n"
            "                   'VALUE R G B OPACITY' (optional first line 'units data' for\n"
            "                   data values; default: values normalised to [0, 1] over the\n"
            "                   volume's min..max). OPACITY is per voxel length (the smallest\n"
            "                   spacing). Default: phantom for shepp-logan, ml for\n"
            "                   marschner-lobb, ct-bone otherwise. ct-bone and ct-soft take\n"
            "                   their form in Hounsfield units where the file says HU\n"
            "                   (NRRD 'sample units: HU'; NIfTI scl_slope 1, scl_inter\n"
            "                   -1024 or -1000)\n"
            "  --step S         sample distance in voxels of the smallest spacing (default 0.5)\n"
            "  --shade          gradient shading baked into the colour (opacity unchanged):\n"
            "                   colour x (0.3 + 0.7 |n.l|), n from central differences of the\n"
            "                   trilinear field, l a headlight of the generating camera (along\n"
            "                   its view axis); no normal where the gradient is 0: the TF's\n"
            "                   colour. Off by default for every input and preset\n"
            "  --background C   R,G,B in 0..255 under PNG images (default 0,0,0)\n"
            "  --threads N      worker threads (default: all online cores)\n");
    if (want_vdi)
        fprintf(f,
                "  --gamma G        merge threshold of Eq. 5 on colour and length-corrected\n"
                "                   opacity (default %g; 0 keeps every sample)\n"
                "  --max-per-list K at most K supersegments per list (default 0: unlimited)\n"
                "  --cap S          how lists over K shrink: resegment (default: a larger\n"
                "                   gamma for that ray), merge (the most similar neighbours),\n"
                "                   smear (the paper's: the K-th swallows the rest)\n"
                "  --budget B       about B supersegments per non-empty list on average;\n"
                "                   gamma is chosen (--gamma is ignored)\n"
                "  --budget-mode M  global (default: one gamma for the image) or per-ray\n"
                "  --image GT.png   also write the plain raycast image of the same pass\n"
                "  --brick BOX      a partial VDI of the half-open voxel box [X0,X1)x[Y0,Y1)x\n"
                "                   [Z0,Z1) with the whole volume's camera and normalisation,\n"
                "                   for `vdi merge` (spec §15; raw and uncompressed NRRD read\n"
                "                   only the box and a one-voxel ghost layer, with --shade two\n"
                "                   more voxels past X1, Y1, Z1 for the whole volume's\n"
                "                   gradient; not with --budget)\n"
                "  --range MIN,MAX  normalise the TF over MIN..MAX (default: the volume's range;\n"
                "                   with --brick, found by a streamed pass over the input)\n"
                "  --json           width, height, lists, nonempty_lists, supersegments,\n"
                "                   bytes, ms (raycast and supersegments only), write_ms,\n"
                "                   gamma (null for a per-ray budget), samples\n",
                DEFAULT_GAMMA);
    else
        fprintf(f, "  --light L        with --shade: camera (default; the light follows the view,\n"
                   "                   --orbit included) or generating (the light of the camera\n"
                   "                   without --orbit, which a VDI encoded with these flags keeps)\n"
                   "  --json           ms (the raycast alone, as encode's ms), width, height,\n"
                   "                   samples\n");
}

/* One line on stderr (CLI.md); want_vdi is kept so that every call site
 * reads alike for encode and raycast. */
static int usage_error(const char *cmd, int want_vdi, const char *fmt, const char *arg)
{
    (void)want_vdi;
    return cli_error(CLI_USAGE, cmd, fmt, arg);
}

/* The file that INPUT names (FILE, or raw:PATH:...) must be readable and
 * not a directory, before the volume reader starts. */
static int input_check(const char *cmd, const char *input)
{
    char path[4096];
    const char *end;
    if (strncmp(input, "phantom:", 8) == 0)
        return CLI_OK;
    if (strncmp(input, "raw:", 4) != 0)
        return cli_check_input(cmd, input) ? CLI_FAIL : CLI_OK;
    end = strchr(input + 4, ':');
    if (!end || (size_t)(end - input - 4) >= sizeof path)
        return CLI_OK; /* the reader names what is wrong with the form */
    memcpy(path, input + 4, (size_t)(end - input - 4));
    path[end - input - 4] = '\0';
    return cli_check_input(cmd, path) ? CLI_FAIL : CLI_OK;
}

static int write_png(const char *cmd, const char *path, const float *rgba, uint32_t w,
                     uint32_t h, const uint8_t bg[3])
{
    vdi_rgb8 img = { 0, 0, NULL };
    vdi_img_result ir = vdi_rgb8_alloc(&img, w, h);
    if (ir == VDI_IMG_OK)
        ir = vdi_rgba_to_rgb8(rgba, w, h, bg, &img);
    if (ir == VDI_IMG_OK)
        ir = cli_png_write(path, &img);
    vdi_rgb8_free(&img);
    if (ir != VDI_IMG_OK)
        return cli_error(CLI_FAIL, cmd, "%s: %s", path, cli_img_message(ir));
    return CLI_OK;
}

int encode_main(int argc, char **argv, int want_vdi)
{
    const char *cmd = want_vdi ? "encode" : "raycast";
    const char *input = NULL, *out = NULL, *image = NULL, *tfname = NULL, *v;
    cli_camera cam;
    vdi_raycast_options ro;
    vdi_raycast_output res;
    vdi_volume *vol = NULL;
    vdi_brick brick;
    encode_brick eb;
    vdi_tf tf;
    vdi_header hdr;
    vdi_enc_error ee;
    vdi_enc_result er;
    uint8_t bg[3] = { 0, 0, 0 };
    double bmin[3], bmax[3], t0, ms, write_ms = 0.0, d;
    int json = 0, i, rc = CLI_FAIL, gamma_given = 0, light_generating = 0, light_given = 0;
    long n;
    cli_progress prog = { -1, NULL };
    uint64_t bytes = 0;

    cli_camera_defaults(&cam);
    memset(&eb, 0, sizeof eb);
    memset(&ro, 0, sizeof ro);
    memset(&res, 0, sizeof res);
    ro.seg.gamma = DEFAULT_GAMMA;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        int c = cli_camera_flag(&cam, argc, argv, &i);
        if (c < 0)
            return CLI_USAGE;
        if (c > 0)
            continue;
        if (want_vdi && (c = encode_brick_flag(&eb, cmd, argc, argv, &i)) != 0) {
            if (c < 0)
                return CLI_USAGE;
            continue;
        }
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            usage(stdout, want_vdi);
            return CLI_OK;
        } else if (strcmp(a, "--json") == 0) {
            json = 1;
        } else if (strcmp(a, "-o") == 0) {
            if (!(out = cli_value(argc, argv, &i)))
                return CLI_USAGE;
        } else if (strcmp(a, "--tf") == 0) {
            if (!(tfname = cli_value(argc, argv, &i)))
                return CLI_USAGE;
        } else if (strcmp(a, "--step") == 0) {
            if (!(v = cli_value(argc, argv, &i)))
                return CLI_USAGE;
            if (!cli_parse_double(v, &ro.step) || !(ro.step >= 0.01 && ro.step <= 100.0))
                return usage_error(cmd, want_vdi, "--step wants voxels in 0.01..100, got '%s'", v);
        } else if (strcmp(a, "--background") == 0) {
            if (!(v = cli_value(argc, argv, &i)))
                return CLI_USAGE;
            if (!cli_parse_rgb(v, bg))
                return usage_error(cmd, want_vdi, "--background wants R,G,B in 0..255, got '%s'", v);
        } else if (strcmp(a, "--threads") == 0) {
            if (!(v = cli_value(argc, argv, &i)))
                return CLI_USAGE;
            if (!cli_parse_int(v, 1, 256, &n))
                return usage_error(cmd, want_vdi, "--threads wants 1..256, got '%s'", v);
            ro.threads = (int)n;
        } else if (strcmp(a, "--shade") == 0) {
            ro.shade.model = VDI_SHADE_LAMBERT;
        } else if (!want_vdi && strcmp(a, "--light") == 0) {
            if (!(v = cli_value(argc, argv, &i)))
                return CLI_USAGE;
            if (strcmp(v, "camera") == 0)
                light_generating = 0;
            else if (strcmp(v, "generating") == 0)
                light_generating = 1;
            else
                return usage_error(cmd, want_vdi, "--light wants camera or generating, got '%s'", v);
            light_given = 1;
        } else if (want_vdi && strcmp(a, "--gamma") == 0) {
            if (!(v = cli_value(argc, argv, &i)))
                return CLI_USAGE;
            if (!cli_parse_double(v, &ro.seg.gamma) || ro.seg.gamma < 0.0)
                return usage_error(cmd, want_vdi, "--gamma wants a number >= 0, got '%s'", v);
            gamma_given = 1;
        } else if (want_vdi && strcmp(a, "--max-per-list") == 0) {
            if (!(v = cli_value(argc, argv, &i)))
                return CLI_USAGE;
            if (!cli_parse_int(v, 0, 65535, &n))
                return usage_error(cmd, want_vdi, "--max-per-list wants 0..65535, got '%s'", v);
            ro.seg.max_per_list = (uint32_t)n;
        } else if (want_vdi && strcmp(a, "--cap") == 0) {
            if (!(v = cli_value(argc, argv, &i)))
                return CLI_USAGE;
            if (strcmp(v, "merge") == 0)
                ro.seg.cap = VDI_CAP_MERGE;
            else if (strcmp(v, "resegment") == 0)
                ro.seg.cap = VDI_CAP_RESEGMENT;
            else if (strcmp(v, "smear") == 0)
                ro.seg.cap = VDI_CAP_SMEAR;
            else
                return usage_error(cmd, want_vdi, "--cap wants merge, resegment or smear, got '%s'", v);
        } else if (want_vdi && strcmp(a, "--budget") == 0) {
            if (!(v = cli_value(argc, argv, &i)))
                return CLI_USAGE;
            if (!cli_parse_double(v, &ro.budget) || !(ro.budget >= 1.0 && ro.budget <= 65535.0))
                return usage_error(cmd, want_vdi, "--budget wants 1..65535, got '%s'", v);
        } else if (want_vdi && strcmp(a, "--budget-mode") == 0) {
            if (!(v = cli_value(argc, argv, &i)))
                return CLI_USAGE;
            if (strcmp(v, "global") == 0)
                ro.budget_mode = VDI_BUDGET_GLOBAL;
            else if (strcmp(v, "per-ray") == 0)
                ro.budget_mode = VDI_BUDGET_PER_RAY;
            else
                return usage_error(cmd, want_vdi, "--budget-mode wants global or per-ray, got '%s'", v);
        } else if (want_vdi && strcmp(a, "--image") == 0) {
            if (!(image = cli_value(argc, argv, &i)))
                return CLI_USAGE;
        } else if (a[0] == '-' && a[1] != '\0') {
            return usage_error(cmd, want_vdi, "unknown flag '%s'", a);
        } else if (!input) {
            input = a;
        } else {
            return usage_error(cmd, want_vdi, "too many arguments ('%s')", a);
        }
    }
    if (!input)
        return usage_error(cmd, want_vdi, "needs an INPUT volume%s", "");
    if (!out)
        return usage_error(cmd, want_vdi, want_vdi ? "needs -o OUT.vdi%s" : "needs -o OUT.png%s", "");
    if (json && (strcmp(out, "-") == 0 || (image && strcmp(image, "-") == 0)))
        return usage_error(cmd, want_vdi, "--json and an output '-' both want stdout%s", "");
    if (light_given && ro.shade.model == VDI_SHADE_NONE)
        return usage_error(cmd, want_vdi, "--light needs --shade%s", "");
    if (gamma_given && ro.budget > 0.0 && !json)
        fprintf(stderr, "vdi %s: --budget chooses gamma; --gamma is ignored\n", cmd);
    if (!tfname)
        tfname = encode_default_tf(input);
    /* A bare word that is no preset and no file is a misspelt preset (a
     * usage error); a name with '/' or '.' is a file, and its I/O error is
     * errno's. */
    if (vdi_tf_preset(tfname, &tf) != VDI_ENC_OK) {
        if (!strpbrk(tfname, "/.") && access(tfname, F_OK) != 0 && errno == ENOENT)
            return usage_error(cmd, want_vdi, "--tf '%s' is neither a preset (ct-bone, "
                               "ct-soft, mri, phantom, ml) nor a file", tfname);
        if (cli_check_input(cmd, tfname) != 0)
            return CLI_FAIL;
    }
    if (strcmp(input, "-") == 0)
        return usage_error(cmd, want_vdi, "INPUT '-': volumes are read from files "
                           "(a .nhdr names its data file, NIfTI is seeked)%s", "");
    if (input_check(cmd, input) != CLI_OK)
        return CLI_FAIL;

    if (eb.given && ro.budget > 0.0)
        return usage_error(cmd, want_vdi, "--brick needs one gamma for every brick: "
                                          "give --gamma, not --budget%s", "");
    eb.shade = ro.shade.model != VDI_SHADE_NONE;
    if ((rc = encode_brick_load(&eb, cmd, input, &vol, &brick, bmin, bmax, NULL, 0)) != CLI_OK)
        return rc;
    rc = CLI_FAIL;
    ro.brick = eb.given ? &brick : NULL;
    if (vdi_tf_resolve_for(tfname, vol, &tf, &ee) != VDI_ENC_OK) {
        cli_error(CLI_FAIL, cmd, "%s", ee.message);
        goto done;
    }
    memset(&hdr, 0, sizeof hdr);
    if (vdi_camera_orbit(&cam.orbit, bmin, bmax, cam.width, cam.height, &hdr) != VDI_OK) {
        cli_error(CLI_FAIL, cmd, "%s: no camera for this volume (is it flat?)", input);
        goto done;
    }
    hdr.width = cam.width;
    hdr.height = cam.height;
    if (light_generating) {
        /* The generating camera: these flags without --orbit. */
        vdi_orbit g = cam.orbit;
        vdi_header gh;
        g.orbit_deg = 0.0;
        memset(&gh, 0, sizeof gh);
        if (vdi_camera_orbit(&g, bmin, bmax, cam.width, cam.height, &gh) != VDI_OK) {
            cli_error(CLI_FAIL, cmd, "%s: no camera for this volume (is it flat?)", input);
            goto done;
        }
        ro.shade.fixed_light = 1;
        vdi_shade_headlight(&gh, ro.shade.light);
    }
    ro.want_vdi = want_vdi;
    ro.no_image = want_vdi && !image;
    if (cli_stderr_is_tty()) {
        prog.cmd = cmd;
        ro.progress = cli_progress_show;
        ro.progress_user = &prog;
    }

    t0 = cli_now_ms();
    er = vdi_raycast(vol, &tf, &hdr, &ro, &res, &ee);
    ms = cli_now_ms() - t0;
    cli_progress_end(&prog);
    if (er != VDI_ENC_OK) {
        cli_error(CLI_FAIL, cmd, "%s: %s", input, ee.message);
        goto done;
    }

    if (want_vdi) {
        vdi_error fe;
        vdi_result fr;
        char stage[4096];
        int staged;
        /* Opacity code 0 changes no pixel from any view (vdi.h). */
        uint64_t dropped = 0, p;
        fr = vdi_image_drop_transparent(res.vdi, &dropped);
        if (fr == VDI_OK && dropped) {
            res.nonempty_lists = 0;
            for (p = 0; p < (uint64_t)hdr.width * hdr.height; p++)
                res.nonempty_lists += res.vdi->offsets[p + 1] > res.vdi->offsets[p];
        }
        if (fr == VDI_OK)
            fr = vdi_image_set_meta(res.vdi, "source", input);
        if (fr != VDI_OK) {
            cli_error(CLI_FAIL, cmd, "%s: %s", out, vdi_result_string(fr));
            goto done;
        }
        if (eb.given && encode_brick_meta(res.vdi, &brick, vol, &ro, res.gamma, cmd, out) != CLI_OK)
            goto done;
        /* Both outputs or neither (cli.h): the .vdi goes to a staged name
         * first when there is a PNG to write too (not when it is stdout). */
        staged = image && strcmp(out, "-") != 0;
        if (staged && cli_stage_name(out, stage, sizeof stage) != 0) {
            cli_error(CLI_FAIL, cmd, "%s: path too long", out);
            goto done;
        }
        cli_commit_begin();
        t0 = cli_now_ms();
        fr = cli_vdi_write(res.vdi, staged ? stage : out, &bytes, &fe);
        write_ms = cli_now_ms() - t0;
        if (fr != VDI_OK) {
            cli_commit_end();
            cli_error(CLI_FAIL, cmd, "%s: %s%s%s", out, fe.rule[0] ? fe.rule : "",
                      fe.rule[0] ? " " : "", fe.message[0] ? fe.message : vdi_result_string(fr));
            goto done;
        }
        if (image && write_png(cmd, image, res.rgba, hdr.width, hdr.height, bg) != CLI_OK) {
            if (staged)
                remove(stage);
            cli_commit_end();
            goto done;
        }
        if (staged && cli_stage_commit(stage, out) != 0) {
            cli_commit_end();
            cli_error(CLI_FAIL, cmd, "%s: cannot rename %s into place", out, stage);
            goto done;
        }
        cli_commit_end();
    } else {
        int wr;
        cli_commit_begin();
        wr = write_png(cmd, out, res.rgba, hdr.width, hdr.height, bg);
        cli_commit_end();
        if (wr != CLI_OK)
            goto done;
    }

    {
        /* The one-line summary: stdout, or stderr when stdout is JSON. */
        FILE *f = json || strcmp(out, "-") == 0 || (image && strcmp(image, "-") == 0)
                      ? stderr : stdout;
        d = want_vdi && res.nonempty_lists ? (double)res.vdi->count / res.nonempty_lists : 0.0;
        char gs[32];
        if (res.gamma == res.gamma)
            snprintf(gs, sizeof gs, "gamma %.4g", res.gamma);
        else
            snprintf(gs, sizeof gs, "gamma per ray");
        if (want_vdi)
            fprintf(f, "%s: %ux%u, %llu supersegments in %llu of %llu lists (%.2f each), "
                       "%llu bytes, %s; %.1f ms (+%.1f ms write)\n",
                    out, hdr.width, hdr.height, (unsigned long long)res.vdi->count,
                    (unsigned long long)res.nonempty_lists,
                    (unsigned long long)hdr.width * hdr.height, d, (unsigned long long)bytes,
                    gs, ms, write_ms);
        else
            fprintf(f, "%s: %ux%u, %llu samples; %.1f ms\n", out, hdr.width, hdr.height,
                    (unsigned long long)res.samples, ms);
    }
    if (json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_int(&j, "width", (long long)hdr.width);
        cli_json_int(&j, "height", (long long)hdr.height);
        if (want_vdi) {
            cli_json_int(&j, "lists", (long long)hdr.width * hdr.height);
            cli_json_int(&j, "nonempty_lists", (long long)res.nonempty_lists);
            cli_json_int(&j, "supersegments", (long long)res.vdi->count);
            cli_json_int(&j, "bytes", (long long)bytes);
        }
        cli_json_num(&j, "ms", ms);
        if (want_vdi) {
            cli_json_num(&j, "write_ms", write_ms);
            cli_json_num(&j, "gamma", res.gamma);
        }
        cli_json_int(&j, "samples", (long long)res.samples);
        cli_json_end(&j);
    }
    rc = CLI_OK;
done:
    vdi_raycast_output_free(&res);
    vdi_volume_destroy(vol);
    return rc;
}

int cmd_encode(int argc, char **argv)
{
    return encode_main(argc, argv, 1);
}
