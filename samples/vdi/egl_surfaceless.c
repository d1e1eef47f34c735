/* egl_surfaceless.c — see egl_surfaceless.h. */
#include "egl_surfaceless.h"

#include <EGL/eglext.h>
#include <stdio.h>

vdi_gles2_proc egl_surfaceless_proc(void *user, const char *name)
{
    (void)user;
    return (vdi_gles2_proc)eglGetProcAddress(name);
}

void egl_surfaceless_close(egl_surfaceless *e)
{
    if (e->dpy != EGL_NO_DISPLAY) {
        eglMakeCurrent(e->dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        if (e->ctx != EGL_NO_CONTEXT)
            eglDestroyContext(e->dpy, e->ctx);
        eglTerminate(e->dpy);
    }
    e->dpy = EGL_NO_DISPLAY;
    e->ctx = EGL_NO_CONTEXT;
}

int egl_surfaceless_open(egl_surfaceless *e, char *err, size_t errlen)
{
    static const EGLint cfg_attr[] = { EGL_RENDERABLE_TYPE, EGL_OPENGL_ES2_BIT, EGL_NONE };
    static const EGLint ctx_attr[] = { EGL_CONTEXT_CLIENT_VERSION, 2, EGL_NONE };
    PFNEGLGETPLATFORMDISPLAYEXTPROC get_display =
        (PFNEGLGETPLATFORMDISPLAYEXTPROC)eglGetProcAddress("eglGetPlatformDisplayEXT");
    EGLConfig cfg = NULL;
    EGLint n = 0, major, minor;

    e->dpy = EGL_NO_DISPLAY;
    e->ctx = EGL_NO_CONTEXT;
    if (!get_display) {
        snprintf(err, errlen, "EGL lacks eglGetPlatformDisplayEXT");
        return -1;
    }
    e->dpy = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, NULL);
    if (e->dpy == EGL_NO_DISPLAY || !eglInitialize(e->dpy, &major, &minor)) {
        snprintf(err, errlen, "no EGL surfaceless display (Mesa's EGL needed)");
        e->dpy = EGL_NO_DISPLAY;
        return -1;
    }
    if (!eglBindAPI(EGL_OPENGL_ES_API) || !eglChooseConfig(e->dpy, cfg_attr, &cfg, 1, &n)) {
        snprintf(err, errlen, "no EGL config for OpenGL ES 2");
        egl_surfaceless_close(e);
        return -1;
    }
    /* EGL_KHR_no_config_context lets a surfaceless context go without one. */
    e->ctx = eglCreateContext(e->dpy, n > 0 ? cfg : (EGLConfig)0, EGL_NO_CONTEXT, ctx_attr);
    if (e->ctx == EGL_NO_CONTEXT ||
        !eglMakeCurrent(e->dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, e->ctx)) {
        snprintf(err, errlen, "cannot create or bind an OpenGL ES 2 context (EGL error 0x%x)",
                 (unsigned)eglGetError());
        egl_surfaceless_close(e);
        return -1;
    }
    return 0;
}
