/*
 * cmd_trace.c - `polyhit trace MESH RAYS -o HITS`: batch closest-hit,
 * occlusion or crossing-count queries on ray files (docs/formats.md).
 */
#include "cli.h"
#include "commands.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const trace_help =
    "usage: polyhit trace MESH RAYS -o OUT [--occluded | --count] [--rule evenodd|nonzero]\n"
    "                     [--quality fast|default|high] [--threads N] [--stats]\n"
    "\n"
    "Casts every ray of RAYS against MESH and writes one record a ray to OUT, in the\n"
    "rays' order (formats: docs/formats.md; names ending in .txt are text):\n"
    "  default      closest hit: float t (+inf on a miss), uint32 face (the 0-based\n"
    "               face index in MESH's own order; 0xFFFFFFFF on a miss), float u, v\n"
    "  --occluded   one byte a ray: 1 if anything is hit in [tmin, tmax], else 0\n"
    "  --count      uint32 a ray: the number of surface crossings in [tmin, tmax],\n"
    "               each crossing counted once (also through edges and vertices)\n"
    "\n"
    "  --rule R     fill rule for faces that wind more than once: evenodd (default)\n"
    "               or nonzero\n"
    "  --quality Q  BVH build: fast, default, or high (for static scenes: also tries\n"
    "               splitting large faces into several references, docs/scene.md);\n"
    "               the output does not depend on Q\n"
    "  --threads N  worker threads (default: all cores); the output does not depend on N\n"
    "  --stats      print one line: faces= rays= build_ms= trace_ms= mrays= kernel= hits=\n"
    "               (trace_ms and mrays cover tracing only; kernel: the traversal this\n"
    "               CPU runs, scalar, avx2, avx512, or avx2-quads / avx512-quads for\n"
    "               scenes mostly of quads; with --count, hits= is the sum of the counts)\n"
    "\n"
    "u, v: for a triangle, the barycentric weights of its vertices 1 and 2; for a face\n"
    "of n > 3 vertices, the coordinates of the hit in the frame of v0, v1 - v0 and\n"
    "v(n-1) - v0 (the same numbers for a triangle; the usual (u, v) for a square).\n";

/* u, v of an n-gon hit in the frame (v0; v1 - v0, v(n-1) - v0), from the fan
 * weights the scene reports: solve p - v0 = a e1 + b e2 by least squares (the
 * 2x2 normal equations), which is exact for planar faces. */
static void ngon_uv(const ph_mesh *m, const ph_hit *h, float *u, float *v)
{
    const uint32_t b = m->face_offsets[h->face_id], n = m->face_offsets[h->face_id + 1] - b;
    const uint32_t *c = m->corner_vertex + b;
    const float *p0 = m->positions + 3 * (size_t)c[0];
    const float *pa = m->positions + 3 * (size_t)c[h->fan + 1];
    const float *pb = m->positions + 3 * (size_t)c[h->fan + 2];
    const float *p1 = m->positions + 3 * (size_t)c[1];
    const float *pn = m->positions + 3 * (size_t)c[n - 1];
    double d[3], e1[3], e2[3];
    for (int k = 0; k < 3; k++) {
        d[k] = (double)h->u * (pa[k] - p0[k]) + (double)h->v * (pb[k] - p0[k]);
        e1[k] = (double)p1[k] - p0[k];
        e2[k] = (double)pn[k] - p0[k];
    }
    const double g11 = e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2];
    const double g22 = e2[0] * e2[0] + e2[1] * e2[1] + e2[2] * e2[2];
    const double g12 = e1[0] * e2[0] + e1[1] * e2[1] + e1[2] * e2[2];
    const double r1 = d[0] * e1[0] + d[1] * e1[1] + d[2] * e1[2];
    const double r2 = d[0] * e2[0] + d[1] * e2[1] + d[2] * e2[2];
    const double det = g11 * g22 - g12 * g12;
    if (!(fabs(det) > 1e-12 * g11 * g22)) { /* v1, v0, v(n-1) collinear: no frame */
        *u = NAN;
        *v = NAN;
        return;
    }
    *u = (float)((r1 * g22 - r2 * g12) / det);
    *v = (float)((r2 * g11 - r1 * g12) / det);
}

int ph_cmd_trace(int argc, char **argv)
{
    const char *mesh_path = NULL, *rays_path = NULL, *out_path = NULL, *val;
    bool occluded = false, count = false, stats = false, bad = false;
    ph_fill_rule rule = PH_RULE_EVEN_ODD;
    ph_build_quality quality = PH_BUILD_QUALITY_DEFAULT;
    int threads = 0;
    for (int i = 1; i < argc && !bad; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            fputs(trace_help, stdout);
            return 0;
        } else if (!strcmp(argv[i], "--occluded")) {
            occluded = true;
        } else if (!strcmp(argv[i], "--count")) {
            count = true;
        } else if (!strcmp(argv[i], "--stats")) {
            stats = true;
        } else if (cli_opt(argc, argv, &i, "-o", &val, &bad, "trace") ||
                   cli_opt(argc, argv, &i, "--output", &val, &bad, "trace")) {
            out_path = val;
        } else if (cli_opt(argc, argv, &i, "--rule", &val, &bad, "trace")) {
            bad = bad || !cli_parse_rule("trace", val, &rule);
        } else if (cli_opt(argc, argv, &i, "--quality", &val, &bad, "trace")) {
            bad = bad || !cli_parse_quality("trace", val, &quality);
        } else if (cli_opt(argc, argv, &i, "--threads", &val, &bad, "trace")) {
            bad = bad || !cli_parse_int("trace", "--threads", val, 1, 4096, &threads);
        } else if (argv[i][0] == '-' && argv[i][1]) {
            cli_error("trace", "unknown option '%s' (see polyhit trace --help)", argv[i]);
            return 2;
        } else if (!mesh_path) {
            mesh_path = argv[i];
        } else if (!rays_path) {
            rays_path = argv[i];
        } else {
            cli_error("trace", "unexpected argument '%s'", argv[i]);
            return 2;
        }
    }
    if (bad)
        return 2;
    if (occluded && count) {
        cli_error("trace", "--occluded and --count are exclusive");
        return 2;
    }
    if (!mesh_path || !rays_path || !out_path) {
        cli_error("trace", "needs MESH, RAYS and -o OUT (see polyhit trace --help)");
        return 2;
    }
    ph_error err = { 0 };
    ph_ray *rays = NULL;
    size_t n = 0;
    if (ph_rays_read_file(rays_path, NULL, &rays, &n, &err) != PH_OK) {
        cli_error_record("trace", &err);
        return 1;
    }
    ph_mesh mesh;
    if (!cli_load_mesh("trace", mesh_path, &mesh)) {
        ph_array_free(NULL, rays, n * sizeof *rays);
        return 1;
    }
    ph_scene *scene;
    double build_ms = 0;
    if (!cli_make_scene("trace", &mesh, rule, quality, threads, &scene, &build_ms)) {
        ph_mesh_destroy(&mesh);
        ph_array_free(NULL, rays, n * sizeof *rays);
        return 1;
    }
    int rc = 0;
    size_t hits = 0;
    double trace_ms = 0;
    if (count) {
        uint32_t *cnt = n ? malloc(n * sizeof *cnt) : NULL;
        if (n && !cnt) {
            cli_error("trace", "out of memory for %zu results", n);
            rc = 1;
        } else {
            const double t0 = cli_now_ms();
            ph_scene_count_crossings_batch(scene, rays, n, cnt, NULL, threads);
            trace_ms = cli_now_ms() - t0;
            for (size_t i = 0; i < n; i++)
                hits += cnt[i];
            if (ph_counts_write_file(out_path, cnt, n, &err) != PH_OK) {
                cli_error_record("trace", &err);
                rc = 1;
            }
        }
        free(cnt);
    } else if (occluded) {
        uint8_t *occ = n ? malloc(n) : NULL;
        if (n && !occ) {
            cli_error("trace", "out of memory for %zu results", n);
            rc = 1;
        } else {
            const double t0 = cli_now_ms();
            ph_scene_occluded_batch(scene, rays, n, occ, threads);
            trace_ms = cli_now_ms() - t0;
            for (size_t i = 0; i < n; i++)
                hits += occ[i];
            if (ph_bytes_write_file(out_path, occ, n, &err) != PH_OK) {
                cli_error_record("trace", &err);
                rc = 1;
            }
        }
        free(occ);
    } else {
        ph_hit *h = n ? malloc(n * sizeof *h) : NULL;
        ph_hit_record *rec = n ? malloc(n * sizeof *rec) : NULL;
        if (n && (!h || !rec)) {
            cli_error("trace", "out of memory for %zu results", n);
            rc = 1;
        } else {
            const double t0 = cli_now_ms();
            ph_scene_intersect_batch(scene, rays, n, h, threads);
            trace_ms = cli_now_ms() - t0;
            for (size_t i = 0; i < n; i++) {
                rec[i].t = h[i].t;
                rec[i].face = h[i].face_id;
                rec[i].u = h[i].u;
                rec[i].v = h[i].v;
                if (h[i].face_id == PH_INDEX_NONE) {
                    rec[i].t = INFINITY;
                    rec[i].face = PH_FACE_NONE;
                    rec[i].u = rec[i].v = 0.0f;
                    continue;
                }
                hits++;
                if (mesh.face_offsets[h[i].face_id + 1] - mesh.face_offsets[h[i].face_id] > 3)
                    ngon_uv(&mesh, &h[i], &rec[i].u, &rec[i].v);
            }
            if (ph_hits_write_file(out_path, rec, n, &err) != PH_OK) {
                cli_error_record("trace", &err);
                rc = 1;
            }
        }
        free(h);
        free(rec);
    }
    if (stats && rc == 0) {
        ph_scene_stats ss;
        const char *kernel = ph_scene_get_stats(scene, &ss, NULL) == PH_OK ? ss.kernel : "none";
        printf("faces=%zu rays=%zu build_ms=%.3f trace_ms=%.3f mrays=%.3f kernel=%s hits=%zu\n", mesh.face_count, n,
               build_ms, trace_ms, trace_ms > 0 ? (double)n / (trace_ms * 1e3) : 0.0, kernel, hits);
    }
    ph_scene_destroy(scene);
    ph_mesh_destroy(&mesh);
    ph_array_free(NULL, rays, n * sizeof *rays);
    return rc;
}
