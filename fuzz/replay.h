/* replay.h — the plain main of a fuzz target: without libFuzzer it replays
 * files given on the command line, or, with no arguments, every file of
 * the seed corpus (spec/conformance/files) and of tests/crashers, so that
 * the targets also build with gcc and run in `make test`. A target may
 * define VDI_REPLAY_DIRS and VDI_REPLAY_SUFFIXES (brace lists of strings)
 * before including this for other seeds. */
#ifndef VDI_FUZZ_REPLAY_H
#define VDI_FUZZ_REPLAY_H

#include <dirent.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#ifndef VDI_REPLAY_DIRS
#define VDI_REPLAY_DIRS { "spec/conformance/files", "tests/crashers" }
#endif
#ifndef VDI_REPLAY_SUFFIXES
#define VDI_REPLAY_SUFFIXES { ".vdi" }
#endif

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
    static const char *const suffixes[] = VDI_REPLAY_SUFFIXES;
    while ((e = readdir(d)) != NULL) {
        size_t l = strlen(e->d_name), k, match = 0;
        for (k = 0; k < sizeof suffixes / sizeof suffixes[0]; k++) {
            size_t sl = strlen(suffixes[k]);
            match |= l > sl && strcmp(e->d_name + l - sl, suffixes[k]) == 0;
        }
        if (!match)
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
        static const char *const dirs[] = VDI_REPLAY_DIRS;
        for (i = 0; i < (int)(sizeof dirs / sizeof dirs[0]); i++)
            n += replay_dir(dirs[i]);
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
