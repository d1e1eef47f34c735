/* program.c — the GLES2 runtime's program building (compile and link the
 * embedded shader texts of shaders.h, attribute locations bound by name)
 * and the probe of the context: version, extensions (exact tokens, each
 * one can be ignored by options.ignore_extensions), limits, precision. */
#include "internal.h"

#include <stdlib.h>
#include <string.h>

#define VDI__MAX_BLOCK_BOXES 8192u   /* 8192 boxes x 8 corners = 65536 */

static int ignored(const vdi_gles2 *r, const char *name)
{
    return vdi__has_token(r->ignore, name);
}

static int has_ext(const vdi_gles2 *r, const char *exts, const char *name)
{
    return vdi__has_token(exts, name) && !ignored(r, name);
}

/* ---- shaders ------------------------------------------------------------ */

static GLuint compile(vdi_gles2 *r, vdi__shader_id id, unsigned variant)
{
    const char *strs[VDI__SH_MAX_STRINGS];
    GLsizei n = (GLsizei)vdi__shader_strings(id, variant, &r->defs, strs);
    GLuint s = r->gl.CreateShader(vdi__shader_is_vertex(id) ? GL_VERTEX_SHADER
                                                             : GL_FRAGMENT_SHADER);
    GLint ok = 0;
    if (!s)
        return 0;
    r->gl.ShaderSource(s, n, strs, NULL);
    r->gl.CompileShader(s);
    r->gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        r->gl.DeleteShader(s);
        return 0;
    }
    return s;
}

GLuint vdi__link(vdi_gles2 *r, vdi__shader_id vs_id, vdi__shader_id fs_id,
                 unsigned variant, int resolve)
{
    GLuint vs = compile(r, vs_id, variant), fs = compile(r, fs_id, variant), p = 0;
    GLint ok = 0;
    if (vs && fs && (p = r->gl.CreateProgram()) != 0) {
        r->gl.AttachShader(p, vs);
        r->gl.AttachShader(p, fs);
        if (resolve) {
            r->gl.BindAttribLocation(p, 0, "a_pos");
        } else {
            r->gl.BindAttribLocation(p, ATTR_PIX, "a_pix");
            r->gl.BindAttribLocation(p, ATTR_DEPTH, "a_depth");
            r->gl.BindAttribLocation(p, ATTR_COL, "a_col");
        }
        r->gl.LinkProgram(p);
        r->gl.GetProgramiv(p, GL_LINK_STATUS, &ok);
        if (!ok) {
            r->gl.DeleteProgram(p);
            p = 0;
        }
    }
    if (vs)
        r->gl.DeleteShader(vs);
    if (fs)
        r->gl.DeleteShader(fs);
    return p;
}

/* ---- capabilities --------------------------------------------------------- */

vdi_gles2_result vdi__probe(vdi_gles2 *r)
{
    const char *ver = (const char *)r->gl.GetString(GL_VERSION);
    const char *exts = (const char *)r->gl.GetString(GL_EXTENSIONS);
    GLint range[2] = { 0, 0 }, prec = 0;
    if (!ver)
        return VDI_GLES2_ERR_UNSUPPORTED;
    r->desktop = strncmp(ver, "OpenGL ES", 9) != 0;
    if (r->desktop) {
        /* GLSL ES 1.00 shaders on desktop GL need ES2 compatibility. */
        if (!vdi__has_token(exts, "GL_ARB_ES2_compatibility"))
            return VDI_GLES2_ERR_UNSUPPORTED;
        /* 32-bit indices are core desktop GL; the ES names still switch
         * the paths off so the fallbacks are testable there too. */
        r->idx32 = !ignored(r, "GL_OES_element_index_uint");
        r->half = atoi(ver) >= 3 && !ignored(r, "GL_OES_texture_half_float") &&
                  !ignored(r, "GL_EXT_color_buffer_half_float");
        r->half_linear = !ignored(r, "GL_OES_texture_half_float_linear");
    } else {
        r->idx32 = has_ext(r, exts, "GL_OES_element_index_uint");
        r->half = has_ext(r, exts, "GL_OES_texture_half_float") &&
                  has_ext(r, exts, "GL_EXT_color_buffer_half_float");
        r->half_linear = has_ext(r, exts, "GL_OES_texture_half_float_linear");
    }
    if (r->direct_opt)
        r->half = 0;
    r->gl.GetIntegerv(GL_MAX_TEXTURE_SIZE, &r->max_tex);
    r->gl.GetIntegerv(GL_MAX_VIEWPORT_DIMS, r->max_viewport);
    /* the box path pushes its corners out by 4 times the rasterizer's
     * snapping (box.vert); ES 2.0 promises 4 bits at least */
    r->subpixel_bits = 4;
    r->gl.GetIntegerv(GL_SUBPIXEL_BITS, &r->subpixel_bits);
    if (r->subpixel_bits < 4 || r->subpixel_bits > 16)
        r->subpixel_bits = 4;
    if (r->defs.snap) {   /* tests: the snapping box.vert does itself */
        r->subpixel_bits = 0;
        while ((1u << r->subpixel_bits) < r->defs.snap)
            r->subpixel_bits++;
    }
    r->gl.GetShaderPrecisionFormat(GL_FRAGMENT_SHADER, GL_HIGH_FLOAT, range, &prec);
    r->highp = prec > 0;
    r->block_boxes = r->block_opt && r->block_opt < VDI__MAX_BLOCK_BOXES
                         ? r->block_opt : VDI__MAX_BLOCK_BOXES;
    (void)vdi__gl_result(r);   /* a desktop context may flag the ES-only query */
    return VDI_GLES2_OK;
}
