/* spec_tables.c — prints Appendix A of spec/vdi-format.md (the value of
 * every 8-bit colour and opacity code) from the formulas of spec §7, and
 * exits 1 if the library's decoders disagree with the formulas. The test
 * spec_tables.sh compares the output with the appendix in the spec. If the
 * encodings of format/model.c change, change the formulas here with them and
 * regenerate the appendix (build/tests/spec_tables, between the table markers). */
#include "vdi.h"

#include <stdio.h>
#include <string.h>

static unsigned bits(float f)
{
    unsigned u;
    memcpy(&u, &f, sizeof u);
    return u;
}

int main(void)
{
    int c, bad = 0;
    printf("| code | colour = code/255 | float32 | opacity = code/255 | float32 |\n");
    printf("| ---: | :--- | :--- | :--- | :--- |\n");
    for (c = 0; c < 256; c++) {
        double colour = c / 255.0, opacity = c / 255.0; /* spec §7.1, §7.2 */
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
