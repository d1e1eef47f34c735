/* gl.c — loading the GL entry point table, and exact extension tokens. */
#include "gl.h"

#include <string.h>

int vdi__gl_load(vdi__gl *gl, vdi_gles2_get_proc_fn get_proc, void *user)
{
    int ok = 1;
    if (get_proc) {
#define VDI__GL_GET(type, name) \
        gl->name = (type)get_proc(user, "gl" #name); \
        if (!gl->name) ok = 0;
        VDI__GL_FUNCS(VDI__GL_GET)
#undef VDI__GL_GET
    } else {
#define VDI__GL_LINKED(type, name) gl->name = gl##name;
        VDI__GL_FUNCS(VDI__GL_LINKED)
#undef VDI__GL_LINKED
    }
    return ok;
}

int vdi__has_token(const char *list, const char *name)
{
    size_t n;
    const char *p;
    if (!list || !name || !*name)
        return 0;
    n = strlen(name);
    for (p = list; *p;) {
        const char *e;
        while (*p == ' ')
            p++;
        e = p;
        while (*e && *e != ' ')
            e++;
        if ((size_t)(e - p) == n && memcmp(p, name, n) == 0)
            return 1;
        p = e;
    }
    return 0;
}
