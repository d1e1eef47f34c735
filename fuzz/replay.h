/* replay.h — the plain main of a fuzz target: without libFuzzer it replays
 * files given on the command line, or, with no arguments, every file of
 * the seed corpus (spec/conformance/files) and of tests/crashers, so that
 * the targets also build with gcc and run in `make test`. */
#ifndef VDI_FUZZ_REPLAY_H
#define VDI_FUZZ_REPLAY_H

#include <dirent.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#ifndef VDI_LIBFUZZER
static int replay_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    unsigned char *buf;
    long n;
    if (!f)
        return 0;
    if (fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fclose(f);
        return 0;
    }
    buf = (unsigned char *)malloc(n ? (size_t)n : 1);
    if (!buf || fread(buf, 1, (size_t)n, f) != (size_t)n) {
        free(buf);
        fclose(f);
        return 0;
    }
    fclose(f);
    LLVMFuzzerTestOneInput(buf, (size_t)n);
    free(buf);
    return 1;
}

static int replay_dir(const char *dir)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    char path[1024];
    int n = 0;
    if (!d)
        return 0;
    while ((e = readdir(d)) != NULL) {
        size_t l = strlen(e->d_name);
        if (l < 5 || strcmp(e->d_name + l - 4, ".vdi") != 0)
            continue;
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        n += replay_file(path);
    }
    closedir(d);
    return n;
}

int main(int argc, char **argv)
{
    int i, n = 0;
    if (argc > 1) {
        for (i = 1; i < argc; i++)
            n += replay_file(argv[i]);
    } else {
        n += replay_dir("spec/conformance/files");
        n += replay_dir("tests/crashers");
    }
    printf("%s: replayed %d inputs\n", argv[0], n);
    if (n == 0) {
        fprintf(stderr, "no inputs found (run from the repository root)\n");
        return 1;
    }
    return 0;
}
#endif
#endif
