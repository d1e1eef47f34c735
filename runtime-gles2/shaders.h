/* shaders.h — the shader texts (runtime-gles2/shaders/, embedded at build
 * time line by line) and their variants (private). */
#ifndef VDI_GLES2_SHADERS_H
#define VDI_GLES2_SHADERS_H

#include <stddef.h>

enum {
    VDI__SH_GEN_ORTHO = 1u,   /* generating camera orthographic */
    VDI__SH_NEW_ORTHO = 2u,   /* new camera orthographic */
    VDI__SH_GREY = 4u,        /* L+A layout */
    VDI__SH_WALK = 8u,        /* the walk path: bricks of tiles (box.vert/frag) */
    VDI__SH_VARIANTS = 16u    /* every combination is a valid shader */
};

/* The numbers a walk variant is compiled with (unused otherwise). */
typedef struct vdi__shader_defs {
    unsigned tile;       /* VDI_TILE: lists per tile side */
    unsigned maxlist;    /* VDI_MAXLIST: the largest count of a brick column, or
                          * the longest list where a column reads on (bricks.h) */
    char text[96];       /* filled by vdi__shader_strings */
} vdi__shader_defs;

typedef enum vdi__shader_id {
    VDI__SH_BOX_VERT = 0,
    VDI__SH_BOX_FRAG,
    VDI__SH_COUNT_FRAG,
    VDI__SH_RESOLVE_VERT,
    VDI__SH_RESOLVE_FRAG,
    VDI__SH_COUNTRES_FRAG,
    VDI__SH_COUNT
} vdi__shader_id;

/* The strings of a shader with its variant: "#version 100", the defines,
 * then the file's lines. Returns the number of strings (at most
 * VDI__SH_MAX_STRINGS) and fills strs; with VDI__SH_WALK one of them is
 * defs->text, which must outlive strs. */
#define VDI__SH_MAX_STRINGS 400
size_t vdi__shader_strings(vdi__shader_id id, unsigned variant,
                           vdi__shader_defs *defs, const char **strs);
/* 1 for vertex shaders. */
int vdi__shader_is_vertex(vdi__shader_id id);
/* The file name, e.g. "box.vert". */
const char *vdi__shader_name(vdi__shader_id id);

#endif
