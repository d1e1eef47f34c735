/* shaders.c — variants of the embedded shader texts. The same strings go
 * to glShaderSource and, through tests/gles2/dump_shaders, to
 * glslangValidator in make test. */
#include "shaders.h"

#include <stdio.h>
#include "shaders_gen.h"   /* generated from shaders/ by runtime-gles2/module.mk */

static const char *const *const sources[VDI__SH_COUNT] = {
    vdi__src_box_vert, vdi__src_box_frag, vdi__src_count_frag,
    vdi__src_resolve_vert, vdi__src_resolve_frag, vdi__src_countres_frag,
    vdi__src_walk_vert, vdi__src_walk_frag
};
static const char *const names[VDI__SH_COUNT] = {
    "box.vert", "box.frag", "count.frag", "resolve.vert", "resolve.frag",
    "countres.frag", "walk.vert", "walk.frag"
};

size_t vdi__shader_strings(vdi__shader_id id, unsigned variant,
                           vdi__shader_defs *defs, const char **strs)
{
    size_t n = 0, i;
    const char *const *src;
    if ((int)id < 0 || id >= VDI__SH_COUNT)
        return 0;
    src = sources[id];
    strs[n++] = "#version 100\n";
    if (variant & VDI__SH_GEN_ORTHO)
        strs[n++] = "#define GEN_ORTHO 1\n";
    if (variant & VDI__SH_NEW_ORTHO)
        strs[n++] = "#define NEW_ORTHO 1\n";
    if (variant & VDI__SH_GREY)
        strs[n++] = "#define GREY 1\n";
    if (variant & VDI__SH_COUNT_CELLS)
        strs[n++] = "#define COUNT_CELLS 1\n";
    if ((id == VDI__SH_WALK_VERT || id == VDI__SH_WALK_FRAG) && defs) {
        snprintf(defs->text, sizeof defs->text,
                 "#define VDI_TILE %u\n#define VDI_MAXCELLS %u\n#define VDI_MAXLIST %u\n",
                 defs->tile, defs->maxcells, defs->maxlist);
        strs[n++] = defs->text;
    }
    if (id == VDI__SH_BOX_VERT && defs && defs->snap) {
        snprintf(defs->text, sizeof defs->text, "#define VDI_SNAP %u.0\n", defs->snap);
        strs[n++] = defs->text;
    }
    for (i = 0; src[i] && n < VDI__SH_MAX_STRINGS; i++)
        strs[n++] = src[i];
    return n;
}

int vdi__shader_is_vertex(vdi__shader_id id)
{
    return id == VDI__SH_BOX_VERT || id == VDI__SH_RESOLVE_VERT || id == VDI__SH_WALK_VERT;
}

const char *vdi__shader_name(vdi__shader_id id)
{
    if ((int)id < 0 || id >= VDI__SH_COUNT)
        return "?";
    return names[id];
}
