/* keep_dso.c — LD_PRELOADed into the ASan+UBSan pass of make test: a
 * dlclose() that keeps every shared object mapped, so that LeakSanitizer's
 * report at exit can still name the module of each leak's allocating
 * frame (Mesa's driver, OSMesa and LLVM are dlclosed by eglTerminate and
 * by the OSMesa backend before exit, and LSan cannot match a suppression
 * against an unloaded module: it prints "<unknown module>"). With the
 * modules named, tests/reliability/lsan-mesa.supp suppresses leaks whose
 * stack is inside those libraries only. Nothing else changes: symbol
 * lookup, constructors and the returned status are as before (dlclose's
 * only other effect, running destructors and unmapping, is deferred to
 * exit). */
#include <stddef.h>

int dlclose(void *handle);

int dlclose(void *handle)
{
    return handle != NULL ? 0 : -1;
}
