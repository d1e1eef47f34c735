/* spec_tables.c — prints Appendix A of spec/vdi-format.md (the value of
 * every 8-bit colour and opacity code) from the formulas of spec §7, and
 * exits 1 if the library's decoders disagree with the formulas. The test
 * spec_tables.sh compares the output with the appendix in the spec. If the
 * encodings of format/model.c change, change the formulas here with them and
 * regenerate the appendix (build/tests/spec_tables, between the table markers). */
#include "vdi.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static unsigned bits(float f)
{
    unsigned u;
    memcpy(&u, &f, sizeof u);
    return u;
}

/* spec §7.2: a_c = 1 - 2^-lambda_c, lambda_c = 2^(-12 + (c - 1) s),
 * s = (12 + log2 12) / 253; a_0 = 0, a_255 = 1. */
static double opacity_of(int c)
{
    double s = (12.0 + log2(12.0)) / 253.0;
    if (c == 0)
        return 0.0;
    if (c == 255)
        return 1.0;
    return -expm1(-exp2(-12.0 + (double)(c - 1) * s) * log(2.0));
}

int main(void)
{
    int c, bad = 0;
    printf("| code | colour = code/255 | float32 | opacity = 1 - 2^-lambda | float32 |\n");
    printf("| ---: | :--- | :--- | :--- | :--- |\n");
    for (c = 0; c < 256; c++) {
        double colour = c / 255.0, opacity = opacity_of(c); /* spec §7.1, §7.2 */
        float fc = (float)colour, fo = (float)opacity;
        if (bits(fc) != bits(vdi_colour_decode((uint8_t)c)) ||
            bits(fo) != bits(vdi_alpha_decode((uint8_t)c)) ||
            vdi_colour_encode(colour) != c || vdi_alpha_encode(opacity) != c) {
            fprintf(stderr, "code %d: library and formula disagree\n", c);
            bad = 1;
        }
        printf("| %d | %.17g | 0x%08x | %.17g | 0x%08x |\n", c, colour, bits(fc), opacity,
               bits(fo));
    }
    return bad;
}
