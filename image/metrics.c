/* metrics.c — the image metrics of `vdi diff` (../shared/CLI.md): RMSE,
 * PSNR, SSIM and max abs error of two 8-bit RGB images.
 *
 * SSIM follows Wang, Bovik, Sheikh, Simoncelli 2004 (Eq. 13) with an 11x11
 * Gaussian window of sigma 1.5 (the 1-D taps exp(-k^2 / 2 sigma^2),
 * k = -5..5, normalised to sum 1), K1 = 0.01, K2 = 0.03, L = 255 and
 * population (not sample) moments. It is the mean of the SSIM map over
 * every window that lies fully inside the image, per channel, then the mean
 * of R, G and B. This is exactly what scikit-image's structural_similarity
 * computes with gaussian_weights=True, sigma=1.5,
 * use_sample_covariance=False, data_range=255, channel_axis=-1 (it filters
 * the whole image, then crops 5 pixels from each border before the mean);
 * tests/image checks the two against each other.
 *
 * Images with a side shorter than 11 pixels have no full window; for them
 * each channel's SSIM uses one window covering the whole image with uniform
 * weights (global means, variances and covariance). */
#include "vdi_image.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define WIN_R 5            /* window radius: 11 taps = int(3.5 sigma + 0.5) */
#define WIN_SIGMA 1.5
#define SSIM_K1 0.01
#define SSIM_K2 0.03
#define PEAK 255.0
#define PSNR_CAP 100.0

static double ssim_term(double mx, double my, double vx, double vy, double cxy)
{
    const double c1 = (SSIM_K1 * PEAK) * (SSIM_K1 * PEAK);
    const double c2 = (SSIM_K2 * PEAK) * (SSIM_K2 * PEAK);
    /* Eq. 13 of Wang et al. 2004; c1, c2 > 0 keep the denominator > 0. */
    return ((2.0 * mx * my + c1) * (2.0 * cxy + c2)) /
           ((mx * mx + my * my + c1) * (vx + vy + c2));
}

/* Channel c of two images, small case: one uniform window over everything. */
static double ssim_global(const vdi_rgb8 *a, const vdi_rgb8 *b, int c)
{
    size_t i, n = (size_t)a->width * a->height;
    double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0, mx, my;
    for (i = 0; i < n; i++) {
        double x = a->pixels[3 * i + c], y = b->pixels[3 * i + c];
        sx += x; sy += y;
    }
    mx = sx / (double)n;
    my = sy / (double)n;
    for (i = 0; i < n; i++) {
        double x = a->pixels[3 * i + c] - mx, y = b->pixels[3 * i + c] - my;
        sxx += x * x; syy += y * y; sxy += x * y;
    }
    return ssim_term(mx, my, sxx / (double)n, syy / (double)n, sxy / (double)n);
}

/* Channel c, full windows only. tmp holds 5 * width * height doubles: the
 * horizontally filtered x, y, xx, yy, xy. */
static double ssim_windows(const vdi_rgb8 *a, const vdi_rgb8 *b, int c,
                           const double g[2 * WIN_R + 1], double *tmp)
{
    const size_t w = a->width, h = a->height;
    const size_t plane = w * h;
    double *hx = tmp, *hy = tmp + plane, *hxx = tmp + 2 * plane,
           *hyy = tmp + 3 * plane, *hxy = tmp + 4 * plane;
    double sum = 0.0;
    size_t x, y;
    int k;

    /* Horizontal pass, for the columns whose window fits. */
    for (y = 0; y < h; y++)
        for (x = WIN_R; x + WIN_R < w; x++) {
            double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
            for (k = -WIN_R; k <= WIN_R; k++) {
                size_t i = 3 * (y * w + x + (size_t)(ptrdiff_t)k) + (size_t)c;
                double p = a->pixels[i], q = b->pixels[i], wk = g[k + WIN_R];
                sx += wk * p;
                sy += wk * q;
                sxx += wk * p * p;
                syy += wk * q * q;
                sxy += wk * p * q;
            }
            hx[y * w + x] = sx; hy[y * w + x] = sy;
            hxx[y * w + x] = sxx; hyy[y * w + x] = syy; hxy[y * w + x] = sxy;
        }
    /* Vertical pass and the map's mean, in the same order as the crop. */
    for (y = WIN_R; y + WIN_R < h; y++)
        for (x = WIN_R; x + WIN_R < w; x++) {
            double mx = 0, my = 0, mxx = 0, myy = 0, mxy = 0;
            for (k = -WIN_R; k <= WIN_R; k++) {
                size_t i = (y + (size_t)(ptrdiff_t)k) * w + x;
                double wk = g[k + WIN_R];
                mx += wk * hx[i];
                my += wk * hy[i];
                mxx += wk * hxx[i];
                myy += wk * hyy[i];
                mxy += wk * hxy[i];
            }
            sum += ssim_term(mx, my, mxx - mx * mx, myy - my * my, mxy - mx * my);
        }
    return sum / ((double)(w - 2 * WIN_R) * (double)(h - 2 * WIN_R));
}

vdi_img_result vdi_metrics_compute(const vdi_rgb8 *a, const vdi_rgb8 *b,
                                   vdi_metrics *m)
{
    size_t i, n;
    double se = 0.0, maxd = 0.0, mse, ssim = 0.0;
    int c;

    if (!a || !b || !m || !a->pixels || !b->pixels || a->width == 0 ||
        a->height == 0)
        return VDI_IMG_ERR_ARG;
    if (a->width != b->width || a->height != b->height)
        return VDI_IMG_ERR_SIZE;
    n = (size_t)a->width * a->height * 3;
    for (i = 0; i < n; i++) {
        double d = (double)a->pixels[i] - (double)b->pixels[i];
        se += d * d;
        if (fabs(d) > maxd)
            maxd = fabs(d);
    }
    mse = se / (double)n;
    m->rmse = sqrt(mse);
    m->max_abs = maxd;
    /* PSNR = 10 log10(255^2 / MSE), capped so identical images give a
     * finite number (CLI.md: at most 100). */
    m->psnr = mse > 0.0 ? 10.0 * log10(PEAK * PEAK / mse) : PSNR_CAP;
    if (m->psnr > PSNR_CAP)
        m->psnr = PSNR_CAP;

    if (a->width < 2 * WIN_R + 1 || a->height < 2 * WIN_R + 1) {
        for (c = 0; c < 3; c++)
            ssim += ssim_global(a, b, c);
    } else {
        double g[2 * WIN_R + 1], gs = 0.0, *tmp;
        size_t plane = (size_t)a->width * a->height;
        int k;
        if (plane > SIZE_MAX / (5 * sizeof *tmp))
            return VDI_IMG_ERR_NOMEM;
        tmp = malloc(5 * plane * sizeof *tmp);
        if (!tmp)
            return VDI_IMG_ERR_NOMEM;
        for (k = -WIN_R; k <= WIN_R; k++) {
            g[k + WIN_R] = exp(-0.5 * (double)(k * k) / (WIN_SIGMA * WIN_SIGMA));
            gs += g[k + WIN_R];
        }
        for (k = 0; k <= 2 * WIN_R; k++)
            g[k] /= gs;
        for (c = 0; c < 3; c++)
            ssim += ssim_windows(a, b, c, g, tmp);
        free(tmp);
    }
    m->ssim = ssim / 3.0;
    return VDI_IMG_OK;
}
