/* kill_at_rename.c — an LD_PRELOAD shim for tests/format/cli_hostile.sh:
 * rename() first raises SIGTERM on the calling process when its target
 * contains $KILL_AT_RENAME, so a test can kill a write at the one moment
 * when a complete temporary file exists beside its output. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>

typedef int (*rename_fn)(const char *, const char *);

int rename(const char *from, const char *to)
{
    static rename_fn real;
    const char *only = getenv("KILL_AT_RENAME");
    if (!real) {
        void *p = dlsym(RTLD_NEXT, "rename");
        memcpy(&real, &p, sizeof real);
    }
    if (only && *only && strstr(to, only))
        raise(SIGTERM);
    return real(from, to);
}
