/* cmd_info.c — `vdi info FILE.vdi [--json]` (../shared/CLI.md): size, list
 * and supersegment counts, bytes per supersegment, the layout the writer
 * chose and each chunk's packed and unpacked size. */
#include "cli.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static void usage(FILE *f)
{
    fprintf(f,
            "usage: vdi info FILE.vdi [--json]\n\n"
            "Describes a .vdi file: image size, lists (pixels), non-empty lists,\n"
            "supersegments, the longest list, file bytes and bytes per supersegment,\n"
            "the layout (rgba or grey, +contiguous when each list stores one depth\n"
            "per supersegment) and every chunk with its packed and unpacked size.\n"
            "The file is validated first (as by vdi validate): a file that breaks a\n"
            "rule exits 2 with the rule on stderr.\n"
            "FILE '-' reads stdin.\n"
            "  --json   one JSON object: width, height, lists, nonempty_lists,\n"
            "           supersegments, max_per_list, bytes, bytes_per_supersegment,\n"
            "           layout, projection, version (\"MAJOR.MINOR\" of the file),\n"
            "           tile_width, tile_height, tiles, depth_near, depth_far,\n"
            "           camera {view, proj (16 numbers each, column-major), bounds_min,\n"
            "           bounds_max, up}, meta {KEY: VALUE}, chunks [{type, packed,\n"
            "           unpacked}]\n");
    fputs(cli_limit_usage, f);
}

static const char *layout_name(uint32_t layout)
{
    switch (layout & (VDI_LAYOUT_GREY | VDI_LAYOUT_CONTIGUOUS)) {
    case VDI_LAYOUT_GREY: return "grey";
    case VDI_LAYOUT_CONTIGUOUS: return "rgba+contiguous";
    case VDI_LAYOUT_GREY | VDI_LAYOUT_CONTIGUOUS: return "grey+contiguous";
    default: return "rgba";
    }
}

/* The one stderr line of CLI.md: file, rule, message. */
static int fail(const char *cmd, const char *path, const vdi_error *e, vdi_result r)
{
    if (e->rule[0])
        return cli_error(CLI_FAIL, cmd, "%s: %s %s", path, e->rule, e->message);
    return cli_error(CLI_FAIL, cmd, "%s: %s%s%s", path, vdi_result_string(r),
                     e->message[0] ? ": " : "", e->message);
}

int cmd_info(int argc, char **argv)
{
    const char *path = NULL;
    vdi_read_options opt;
    int json = 0, i, lf;
    unsigned char *data;
    size_t size, c;
    vdi_reader *rd;
    vdi_error err;
    vdi_result r;
    uint64_t nonempty = 0, lists;
    const vdi_header *h;

    memset(&opt, 0, sizeof opt);
    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            usage(stdout);
            return CLI_OK;
        } else if (strcmp(argv[i], "--json") == 0) {
            json = 1;
        } else if ((lf = cli_limit_flag(&opt.limits, argc, argv, &i)) != 0) {
            if (lf < 0)
                return CLI_USAGE;
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            cli_error(CLI_USAGE, "info", "unknown flag '%s'", argv[i]);
            return CLI_USAGE;
        } else if (!path) {
            path = argv[i];
        } else {
            cli_error(CLI_USAGE, "info", "too many arguments ('%s')", argv[i]);
            return CLI_USAGE;
        }
    }
    if (!path) {
        cli_error(CLI_USAGE, "info", "needs a .vdi file");
        return CLI_USAGE;
    }
    if (cli_read_file(path, &data, &size) != 0)
        return cli_io_error("info", path);
    /* A file that breaks any rule is bad input (exit 2, CLI.md), even when
     * it would parse: info never describes an invalid file as if it were
     * fine. */
    r = vdi_reader_open(data, size, &opt, &rd, &err);
    if (r == VDI_OK && (r = vdi_validate_reader(rd, &nonempty, &err)) != VDI_OK)
        vdi_reader_close(rd);
    if (r != VDI_OK) {
        free(data);
        return fail("info", path, &err, r);
    }
    h = vdi_reader_header(rd);
    lists = (uint64_t)h->width * h->height;
    if (json) {
        cli_json j;
        uint64_t n = vdi_reader_supersegments(rd);
        cli_json_begin(&j, stdout);
        cli_json_int(&j, "width", h->width);
        cli_json_int(&j, "height", h->height);
        cli_json_int(&j, "lists", (long long)lists);
        cli_json_int(&j, "nonempty_lists", (long long)nonempty);
        cli_json_int(&j, "supersegments", (long long)n);
        cli_json_int(&j, "max_per_list", vdi_reader_max_per_list(rd));
        cli_json_int(&j, "bytes", (long long)size);
        cli_json_num(&j, "bytes_per_supersegment", n ? (double)size / (double)n : NAN);
        cli_json_str(&j, "layout", layout_name(h->layout));
        cli_json_str(&j, "projection",
                     h->projection == VDI_ORTHOGRAPHIC ? "orthographic" : "perspective");
        cli_json_int(&j, "tile_width", h->tile_width);
        cli_json_int(&j, "tile_height", h->tile_height);
        cli_json_int(&j, "tiles", vdi_reader_tile_count(rd));
        {
            /* HEAD is the first chunk (R-0106): its payload starts at byte
             * 16 with u16 version_major, u16 version_minor (spec §4.1). */
            char version[16];
            snprintf(version, sizeof version, "%u.%u", data[16] | data[17] << 8,
                     data[18] | data[19] << 8);
            cli_json_str(&j, "version", version);
        }
        cli_json_exact(&j, "depth_near", h->depth_near);
        cli_json_exact(&j, "depth_far", h->depth_far);
        cli_json_object_key(&j, "camera");
        cli_json_num_array(&j, "view", h->view, 16);
        cli_json_num_array(&j, "proj", h->proj, 16);
        cli_json_num_array(&j, "bounds_min", h->bounds_min, 3);
        cli_json_num_array(&j, "bounds_max", h->bounds_max, 3);
        cli_json_num_array(&j, "up", h->up, 3);
        cli_json_object_end(&j);
        cli_json_object_key(&j, "meta");
        for (c = 0; c < vdi_reader_meta_count(rd); c++)
            cli_json_str(&j, vdi_reader_meta(rd, c)->key, vdi_reader_meta(rd, c)->value);
        cli_json_object_end(&j);
        cli_json_array_begin(&j, "chunks");
        for (c = 0; c < vdi_reader_chunk_count(rd); c++) {
            const vdi_chunk_info *ci = vdi_reader_chunk(rd, c);
            cli_json_object_begin(&j);
            cli_json_str(&j, "type", ci->type);
            cli_json_int(&j, "packed", (long long)ci->packed);
            cli_json_int(&j, "unpacked", (long long)ci->unpacked);
            cli_json_object_end(&j);
        }
        cli_json_array_end(&j);
        cli_json_end(&j);
    } else {
        uint64_t n = vdi_reader_supersegments(rd);
        size_t m;
        cli_print_text(stdout, path);
        putchar('\n');
        printf("  size            %u x %u (%s), tiles %u x %u, %u present\n", h->width,
               h->height, h->projection == VDI_ORTHOGRAPHIC ? "orthographic" : "perspective",
               h->tile_width, h->tile_height, vdi_reader_tile_count(rd));
        printf("  lists           %llu, %llu non-empty\n", (unsigned long long)lists,
               (unsigned long long)nonempty);
        printf("  supersegments   %llu, at most %u per list\n", (unsigned long long)n,
               vdi_reader_max_per_list(rd));
        if (n)
            printf("  bytes           %zu (%.3f per supersegment)\n", size,
                   (double)size / (double)n);
        else
            printf("  bytes           %zu\n", size);
        printf("  layout          %s\n", layout_name(h->layout));
        printf("  depth range     [%.9g, %.9g]\n", h->depth_near, h->depth_far);
        for (m = 0; m < vdi_reader_meta_count(rd); m++) {
            printf("  meta            ");
            cli_print_text(stdout, vdi_reader_meta(rd, m)->key);
            printf(" = ");
            cli_print_text(stdout, vdi_reader_meta(rd, m)->value);
            putchar('\n');
        }
        printf("  chunks          type     offset       packed     unpacked\n");
        for (c = 0; c < vdi_reader_chunk_count(rd); c++) {
            const vdi_chunk_info *ci = vdi_reader_chunk(rd, c);
            printf("                  %-4s %10llu %12llu %12llu\n", ci->type,
                   (unsigned long long)ci->offset, (unsigned long long)ci->packed,
                   (unsigned long long)ci->unpacked);
        }
    }
    vdi_reader_close(rd);
    free(data);
    return CLI_OK;
}
