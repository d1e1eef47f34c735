/* dump_shaders.c — writes every shader variant of runtime-gles2, exactly
 * the strings glShaderSource receives (shaders.c), as OUTDIR/NAME.VARIANT
 * .vert|.frag, for glslangValidator (test_gles2_shaders.sh); box.vert's
 * variants 16-31 are 0-15 with the tests' VDI_SNAP define. */
#include "shaders.h"

#include <stdio.h>
#include <string.h>

int main(int argc, char **argv)
{
    unsigned v;
    int id, files = 0;
    if (argc != 2) {
        fprintf(stderr, "usage: dump_shaders OUTDIR\n");
        return 2;
    }
    for (id = 0; id < VDI__SH_COUNT; id++) {
        /* every combination of the variant defines for every shader; the
         * walk shaders with 8 x 8 tiles, rays of up to 1026 columns and lists of up to 65 */
        /* box.vert also with the tests' snapping (VDI_SNAP, files 16-31) */
        unsigned nv = VDI__SH_VARIANTS * (id == VDI__SH_BOX_VERT ? 2u : 1u);
        for (v = 0; v < nv; v++) {
            const char *strs[VDI__SH_MAX_STRINGS];
            const char *name = vdi__shader_name((vdi__shader_id)id);
            vdi__shader_defs defs = { 8u, 1026u, 65u, { 0 }, 0u };
            size_t n, i;
            defs.snap = v >= VDI__SH_VARIANTS ? 16u : 0u;
            n = vdi__shader_strings((vdi__shader_id)id, v % VDI__SH_VARIANTS, &defs, strs);
            char path[512], base[64];
            const char *dot = strrchr(name, '.');
            FILE *f;
            snprintf(base, sizeof base, "%.*s", (int)(dot - name), name);
            snprintf(path, sizeof path, "%s/%s.%u%s", argv[1], base, v, dot);
            if (!(f = fopen(path, "w"))) {
                fprintf(stderr, "cannot write %s\n", path);
                return 1;
            }
            for (i = 0; i < n; i++)
                fputs(strs[i], f);
            fclose(f);
            files++;
        }
    }
    printf("%d shader files\n", files);
    return 0;
}
