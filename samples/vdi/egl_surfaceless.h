/* egl_surfaceless.h — an OpenGL ES 2 context on Mesa's surfaceless EGL
 * platform (EGL_MESA_platform_surfaceless): the context that `vdi render
 * --backend gles2` and `vdi bench` draw in, into an FBO of their own. */
#ifndef VDI_EGL_SURFACELESS_H
#define VDI_EGL_SURFACELESS_H

#include <stddef.h>
#include <EGL/egl.h>
#include "vdi_gles2.h"

typedef struct egl_surfaceless {
    EGLDisplay dpy;   /* EGL_NO_DISPLAY when closed */
    EGLContext ctx;   /* EGL_NO_CONTEXT when closed */
} egl_surfaceless;

/* Opens the display, creates an ES 2 context and makes it current with no
 * surface. 0 on success; else -1 with a reason in err, and e is closed. */
int egl_surfaceless_open(egl_surfaceless *e, char *err, size_t errlen);
/* Releases and destroys the context and terminates the display. */
void egl_surfaceless_close(egl_surfaceless *e);
/* eglGetProcAddress in the shape of vdi_gles2_options.get_proc_address. */
vdi_gles2_proc egl_surfaceless_proc(void *user, const char *name);

#endif
