/* shaders.h — the shader texts (runtime-gles2/shaders/, embedded at build
 * time line by line) and their variants (private). */
#ifndef VDI_GLES2_SHADERS_H
#define VDI_GLES2_SHADERS_H

#include <stddef.h>

enum {
    VDI__SH_GEN_ORTHO = 1u,   /* generating camera orthographic */
    VDI__SH_NEW_ORTHO = 2u,   /* new camera orthographic */
    VDI__SH_GREY = 4u,        /* L+A layout */
    VDI__SH_COUNT_CELLS = 8u, /* walk.frag: counts the columns read instead */
    VDI__SH_VARIANTS = 16u    /* every combination is a valid shader */
};

/* The numbers the walk shaders are compiled with (unused otherwise). */
typedef struct vdi__shader_defs {
    unsigned tile;       /* VDI_TILE: lists per tile side (slabs.h) */
    unsigned maxcells;   /* VDI_MAXCELLS: the most columns a ray crosses */
    unsigned maxlist;    /* VDI_MAXLIST: the longest list */
    char text[128];      /* filled by vdi__shader_strings */
    unsigned snap;       /* box.vert: VDI_SNAP, sub-pixel steps per pixel to snap
                          * the corners to (tests: vdi_gles2_options.snap_bits); 0: none */
} vdi__shader_defs;

typedef enum vdi__shader_id {
    VDI__SH_BOX_VERT = 0,
    VDI__SH_BOX_FRAG,
    VDI__SH_COUNT_FRAG,
    VDI__SH_RESOLVE_VERT,
    VDI__SH_RESOLVE_FRAG,
    VDI__SH_COUNTRES_FRAG,
    VDI__SH_WALK_VERT,
    VDI__SH_WALK_FRAG,
    VDI__SH_COUNT
} vdi__shader_id;

/* The strings of a shader with its variant: "#version 100", the defines,
 * then the file's lines. Returns the number of strings (at most
 * VDI__SH_MAX_STRINGS) and fills strs; for the walk shaders one of them is
 * defs->text, which must outlive strs. */
#define VDI__SH_MAX_STRINGS 400
size_t vdi__shader_strings(vdi__shader_id id, unsigned variant,
                           vdi__shader_defs *defs, const char **strs);
/* 1 for vertex shaders. */
int vdi__shader_is_vertex(vdi__shader_id id);
/* The file name, e.g. "box.vert". */
const char *vdi__shader_name(vdi__shader_id id);

#endif
