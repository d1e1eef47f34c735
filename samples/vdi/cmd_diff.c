/* cmd_diff.c — `vdi diff A.png B.png [--json]`: RMSE, PSNR, SSIM and max abs
 * error of two PNG images (../shared/CLI.md; definitions in image/metrics.c). */
#include "cli.h"
#include "vdi_image.h"

#include <string.h>

static void usage(FILE *f)
{
    fprintf(f,
            "usage: vdi diff A.png B.png [--json]\n\n"
            "Compares two PNG images of the same size (any PNG: converted to 8-bit\n"
            "RGB, alpha over black; one of them may be '-', stdin) and prints\n"
            "  rmse     root mean square error over all R, G, B samples, 8-bit units\n"
            "  psnr     10 log10(255^2 / MSE) in dB, at most 100 (identical: 100)\n"
            "  ssim     Wang et al. 2004: 11x11 Gaussian window, sigma 1.5, K1 0.01,\n"
            "           K2 0.03, windows fully inside the image, mean of R, G and B\n"
            "  max_abs  largest absolute difference of one sample\n"
            "  --json   one JSON object with those four fields\n");
}

int cmd_diff(int argc, char **argv)
{
    const char *path[2] = { NULL, NULL };
    int json = 0, i, np = 0, k;
    vdi_rgb8 img[2];
    vdi_metrics m;
    vdi_img_result r;

    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            usage(stdout);
            return CLI_OK;
        } else if (strcmp(argv[i], "--json") == 0) {
            json = 1;
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            cli_error(CLI_USAGE, "diff", "unknown flag '%s'", argv[i]);
            return CLI_USAGE;
        } else if (np < 2) {
            path[np++] = argv[i];
        } else {
            cli_error(CLI_USAGE, "diff", "too many arguments ('%s')", argv[i]);
            return CLI_USAGE;
        }
    }
    if (np != 2) {
        cli_error(CLI_USAGE, "diff", "needs two PNG files");
        return CLI_USAGE;
    }
    if (strcmp(path[0], "-") == 0 && strcmp(path[1], "-") == 0)
        return cli_error(CLI_USAGE, "diff", "only one of A and B can be '-' (stdin)");
    for (k = 0; k < 2; k++) {
        r = cli_png_read(path[k], &img[k]);
        if (r != VDI_IMG_OK) {
            if (k == 1)
                vdi_rgb8_free(&img[0]);
            return cli_error(CLI_FAIL, "diff", "%s: %s", path[k], cli_img_message(r));
        }
    }
    r = vdi_metrics_compute(&img[0], &img[1], &m);
    if (r != VDI_IMG_OK) {
        int code = cli_error(CLI_FAIL, "diff", "%s (%ux%u) and %s (%ux%u): %s", path[0],
                             img[0].width, img[0].height, path[1], img[1].width,
                             img[1].height, vdi_img_result_string(r));
        vdi_rgb8_free(&img[0]);
        vdi_rgb8_free(&img[1]);
        return code;
    }
    vdi_rgb8_free(&img[0]);
    vdi_rgb8_free(&img[1]);
    if (json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_num(&j, "rmse", m.rmse);
        cli_json_num(&j, "psnr", m.psnr);
        cli_json_num(&j, "ssim", m.ssim);
        cli_json_num(&j, "max_abs", m.max_abs);
        cli_json_end(&j);
    } else {
        printf("rmse %.6g  psnr %.6g dB  ssim %.6g  max_abs %.0f\n", m.rmse, m.psnr,
               m.ssim, m.max_abs);
    }
    return CLI_OK;
}
