/* out.c — what the writers of `vdi bench` share (csv.c, plots.c,
 * summary.c): an output file under DIR, opened or named in an error. */
#include "bench.h"

#include <errno.h>
#include <string.h>

FILE *bench_open_out(const char *dir, const char *name)
{
    char path[1200];
    FILE *f;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    f = fopen(path, "w");
    if (!f)
        cli_error(-1, CMD, "%s: %s", path, strerror(errno));
    return f;
}
