/* result.c — the encoder library's result strings and vdi__enc_fail, the
 * one way every file of the library reports an error. */
#include "internal.h"

#include <stdarg.h>
#include <stdio.h>

static const char *const result_strings[] = {
    "ok",
    "invalid argument",
    "out of memory",
    "cannot open or read the file",
    "bad header field",
    "unsupported volume",
    "voxel data ends early",
    "corrupt voxel data",
    "volume exceeds a reader limit",
    "bad transfer function",
    "cannot start a thread",
    "the format library refused the VDI",
};
typedef char vdi__enc_result_strings_match
    [(sizeof result_strings / sizeof result_strings[0]) == VDI_ENC_RESULT_COUNT ? 1 : -1];

const char *vdi_enc_result_string(vdi_enc_result r)
{
    if ((int)r < 0 || (int)r >= VDI_ENC_RESULT_COUNT)
        return "unknown result code";
    return result_strings[r];
}

vdi_enc_result vdi__enc_fail(vdi_enc_error *err, vdi_enc_result code,
                             const char *fmt, ...)
{
    if (err) {
        va_list ap;
        err->code = code;
        va_start(ap, fmt);
        vsnprintf(err->message, sizeof err->message, fmt, ap);
        va_end(ap);
    }
    return code;
}
