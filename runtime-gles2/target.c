/* target.c — the GLES2 runtime's offscreen target (RGBA16F accumulation,
 * or RGBA8 when drawn at a scale) and the full-viewport pass that resolves
 * it into the caller's framebuffer. */
#include "internal.h"

/* GL tokens of desktop GL used on a desktop context (OSMesa) only. */
#define VDI__GL_RGBA16F 0x881A
#define VDI__GL_HALF_FLOAT 0x140B

void vdi__delete_target(vdi_gles2 *r)
{
    if (r->acc_fbo)
        r->gl.DeleteFramebuffers(1, &r->acc_fbo);
    if (r->acc_tex)
        r->gl.DeleteTextures(1, &r->acc_tex);
    r->acc_fbo = r->acc_tex = 0;
    r->acc_w = r->acc_h = 0;
    r->target_half = 0;
}

/* (Re)allocates the offscreen target when the viewport size or the draw
 * scale changes (never per frame): RGBA16F where it is renderable (and,
 * drawn at a scale, filterable: OES_texture_half_float_linear), else at a
 * scale RGBA8; at scale 1 without RGBA16F there is none (direct drawing).
 * Viewport w x h at scale s: ceil(w / s) x ceil(h / s), upsampled by the
 * resolve pass with GL_LINEAR (bilinear). Falls back to RGBA8, then to
 * direct drawing at scale 1, when a format is not renderable. */
vdi_gles2_result vdi__ensure_target(vdi_gles2 *r, uint32_t vw, uint32_t vh)
{
    GLint prev = 0;
    GLenum status;
    vdi_gles2_result res;
    uint32_t w = (vw + r->scale - 1) / r->scale, h = (vh + r->scale - 1) / r->scale;
    int fhalf = r->half && (r->scale == 1 || r->half_linear);
    if (!fhalf && r->scale == 1) {
        vdi__delete_target(r);
        return VDI_GLES2_OK;
    }
    if (r->acc_tex && r->acc_w == w && r->acc_h == h && r->target_half == fhalf)
        return VDI_GLES2_OK;
    vdi__delete_target(r);
    if (w > (uint32_t)r->max_tex || h > (uint32_t)r->max_tex) {
        r->half = 0;
        r->scale = 1;
        return VDI_GLES2_OK;
    }
    r->gl.GetIntegerv(GL_FRAMEBUFFER_BINDING, &prev);
    r->gl.GenTextures(1, &r->acc_tex);
    r->gl.ActiveTexture(GL_TEXTURE0);
    r->gl.BindTexture(GL_TEXTURE_2D, r->acc_tex);
    r->gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER,
                        r->scale > 1 ? GL_LINEAR : GL_NEAREST);
    r->gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER,
                        r->scale > 1 ? GL_LINEAR : GL_NEAREST);
    r->gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    r->gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    if (!fhalf)
        r->gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, (GLsizei)w, (GLsizei)h, 0, GL_RGBA,
                         GL_UNSIGNED_BYTE, NULL);
    else if (r->desktop)
        r->gl.TexImage2D(GL_TEXTURE_2D, 0, VDI__GL_RGBA16F, (GLsizei)w, (GLsizei)h, 0,
                         GL_RGBA, VDI__GL_HALF_FLOAT, NULL);
    else
        r->gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, (GLsizei)w, (GLsizei)h, 0, GL_RGBA,
                         GL_HALF_FLOAT_OES, NULL);
    if ((res = vdi__gl_result(r)) != VDI_GLES2_OK) {
        vdi__delete_target(r);
        r->gl.BindFramebuffer(GL_FRAMEBUFFER, (GLuint)prev);
        if (res == VDI_GLES2_ERR_GL_OUT_OF_MEMORY)
            return res;
        if (fhalf)
            r->half = 0;
        else
            r->scale = 1;
        return vdi__ensure_target(r, vw, vh);
    }
    r->gl.GenFramebuffers(1, &r->acc_fbo);
    r->gl.BindFramebuffer(GL_FRAMEBUFFER, r->acc_fbo);
    r->gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D,
                               r->acc_tex, 0);
    status = r->gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
    r->gl.BindFramebuffer(GL_FRAMEBUFFER, (GLuint)prev);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
        vdi__delete_target(r);
        /* the tested fallbacks: RGBA8 at a scale, else direct drawing */
        if (fhalf)
            r->half = 0;
        else
            r->scale = 1;
        (void)vdi__gl_result(r);
        return vdi__ensure_target(r, vw, vh);
    }
    r->acc_w = w;
    r->acc_h = h;
    r->target_half = fhalf;
    return vdi__gl_result(r);
}

void vdi__fullscreen(vdi_gles2 *r, GLuint prog, GLint tex_loc, GLuint tex)
{
    r->gl.UseProgram(prog);
    r->gl.ActiveTexture(GL_TEXTURE0);
    r->gl.BindTexture(GL_TEXTURE_2D, tex);
    r->gl.Uniform1i(tex_loc, 0);
    r->gl.BindBuffer(GL_ARRAY_BUFFER, r->quad);
    r->gl.EnableVertexAttribArray(0);
    r->gl.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, 0);
    r->gl.DrawArrays(GL_TRIANGLES, 0, 3);
    r->gl.DisableVertexAttribArray(0);
}
