/* worst_gen.c — writes the worst-case files of worst.h to DIR/NAME.vdi
 * (not a test: the files whose validation spec/rationale.md times). */
#include "worst.h"

int main(int argc, char **argv)
{
    size_t i, nv = sizeof worst_cases / sizeof worst_cases[0];
    size_t nu = sizeof worst_unlimited / sizeof worst_unlimited[0];
    if (argc != 2) {
        fprintf(stderr, "usage: worst_gen DIR\n");
        return 2;
    }
    for (i = 0; i < nv + nu; i++) {
        const worst_spec *s = i < nv ? &worst_cases[i] : &worst_unlimited[i - nv];
        char path[4096];
        size_t size;
        unsigned char *b = worst_file(s, &size);
        FILE *f;
        if (!b) {
            fprintf(stderr, "worst_gen: %s: cannot build\n", s->name);
            return 1;
        }
        snprintf(path, sizeof path, "%s/%s.vdi", argv[1], s->name);
        f = fopen(path, "wb");
        if (!f || fwrite(b, 1, size, f) != size || fclose(f) != 0) {
            fprintf(stderr, "worst_gen: cannot write %s\n", path);
            return 1;
        }
        printf("%s: %zu bytes, %llu supersegments\n", path, size,
               (unsigned long long)(s->lists * s->list_len));
        free(b);
    }
    return 0;
}
