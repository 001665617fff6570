/*
 * test_io_obj.c - the OBJ loader: every statement and corner form it reads,
 * materials through the resolver and from files, the lexical details
 * (continuations, comments, CRLF), the messages of malformed input, and clean
 * failure at every allocation.
 */
#include "io_common.h"

static ph_status load_obj(const char *text, ph_mesh *m, ph_error *err)
{
    return load_text(ph_mesh_load_obj_memory, text, "t.obj", m, err);
}

/* Positions, uvs, normals and the four corner forms land in the right arrays,
 * and faces keep their degree. */
static void test_corner_forms(void)
{
    const char *src =
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 2 0\n"
        "vt 0 0\nvt 1 0\nvt 1 1\n"
        "vn 0 0 1\nvn 0 0 -1\n"
        "f 1 2 3\n"           /* v */
        "f 1/1 2/2 3/3 4/1\n" /* v/vt, a quad */
        "f 1//2 2//2 3//1\n"  /* v//vn */
        "f 1/3/1 2/2/2 3/1/1 5/1/1 4/2/2\n"; /* v/vt/vn, a pentagon */
    ph_mesh m;
    ph_error err;
    CHECK_EQ_INT(load_obj(src, &m, &err), PH_OK);
    CHECK_EQ_INT(m.vertex_count, 5);
    CHECK_EQ_INT(m.face_count, 4);
    CHECK_EQ_INT(m.corner_count, 15);
    CHECK_EQ_INT(FACE_DEGREE(m, 0), 3);
    CHECK_EQ_INT(FACE_DEGREE(m, 1), 4);
    CHECK_EQ_INT(FACE_DEGREE(m, 3), 5);
    CHECK_NEAR(m.positions[3 * 4 + 1], 2.0, 0);
    CHECK_EQ_INT(m.uv_count, 3);
    CHECK_EQ_INT(m.normal_count, 2);
    CHECK(m.corner_uv && m.corner_normal);
    CHECK_EQ_INT(m.corner_uv[0], PH_INDEX_NONE);      /* face 0 has no uvs */
    CHECK_EQ_INT(m.corner_uv[3 + 3], 0);               /* face 1, corner 3: vt 1 */
    CHECK_EQ_INT(m.corner_normal[3 + 3], PH_INDEX_NONE);
    CHECK_EQ_INT(m.corner_normal[7], 1);               /* face 2, corner 0: vn 2 */
    CHECK_EQ_INT(m.corner_uv[7], PH_INDEX_NONE);
    CHECK_EQ_INT(m.corner_vertex[10 + 3], 4);          /* face 3, corner 3: v 5 */
    CHECK_EQ_INT(m.corner_uv[10], 2);
    CHECK_NEAR(m.normals[5], -1.0, 0);
    CHECK(!m.vertex_colors && !m.face_colors && !m.materials && !m.group_names);
    CHECK_EQ_INT(ph_mesh_validate(&m, &err), PH_OK);
    ph_mesh_destroy(&m);
    CHECK(mesh_is_zero(&m));
}

/* Negative indices count back from the latest element of their kind. */
static void test_relative_indices(void)
{
    const char *src = "v 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvt 1 1\nf -3/-2 -2/-1 -1/-1\n"
                      "v 5 5 5\nf -4 -3 -1\n";
    ph_mesh m;
    ph_error err;
    CHECK_EQ_INT(load_obj(src, &m, &err), PH_OK);
    CHECK_EQ_INT(m.face_count, 2);
    CHECK_EQ_INT(m.corner_vertex[0], 0);
    CHECK_EQ_INT(m.corner_vertex[2], 2);
    CHECK_EQ_INT(m.corner_uv[0], 0);
    CHECK_EQ_INT(m.corner_uv[1], 1);
    CHECK_EQ_INT(m.corner_vertex[3], 0);
    CHECK_EQ_INT(m.corner_vertex[5], 3);
    ph_mesh_destroy(&m);
}

/* o and g name groups; a repeated name is the same group; faces before any
 * group have none; 'g' alone is the default group. */
static void test_groups(void)
{
    const char *src = "v 0 0 0\nv 1 0 0\nv 0 1 0\n"
                      "f 1 2 3\n"
                      "o body\nf 1 2 3\n"
                      "g left arm  # a comment\nf 1 2 3\n"
                      "g body\nf 1 2 3\n"
                      "g\nf 1 2 3\n";
    ph_mesh m;
    ph_error err;
    CHECK_EQ_INT(load_obj(src, &m, &err), PH_OK);
    CHECK_EQ_INT(m.group_count, 3);
    CHECK(strcmp(m.group_names[0], "body") == 0);
    CHECK(strcmp(m.group_names[1], "left arm") == 0);
    CHECK(strcmp(m.group_names[2], "default") == 0);
    CHECK_EQ_INT(m.face_group[0], PH_INDEX_NONE);
    CHECK_EQ_INT(m.face_group[1], 0);
    CHECK_EQ_INT(m.face_group[2], 1);
    CHECK_EQ_INT(m.face_group[3], 0);
    CHECK_EQ_INT(m.face_group[4], 2);
    ph_mesh_destroy(&m);
}

static const char *test_mtl =
    "# two materials\r\n"
    "newmtl red\r\nKa 0 0 0\r\nKd 1 0 0\r\n"
    "newmtl grey\r\nKd 0.5\r\nillum 2\r\n"
    "newmtl spectral\r\nKd spectral file.rfl\r\n";

static const void *mem_resolve(void *user, const char *name, size_t *size)
{
    int *calls = user;
    (*calls)++;
    if (strcmp(name, "lib.mtl") != 0)
        return NULL;
    *size = strlen(test_mtl);
    return test_mtl;
}

static void mem_release(void *user, const void *data, size_t size)
{
    (void)data;
    (void)size;
    ((int *)user)[1]++;
}

/* usemtl and mtllib through the memory resolver: materials, face_material and
 * face_colors from Kd, whichever comes first; an undefined material keeps the
 * default colour; a missing library is not an error. */
static void test_materials(void)
{
    const char *src = "v 0 0 0\nv 1 0 0\nv 0 1 0\n"
                      "f 1 2 3\n"
                      "usemtl grey\nf 1 2 3\n"
                      "mtllib missing.mtl\n"
                      "mtllib lib.mtl\n"
                      "usemtl red\nf 1 2 3\n"
                      "usemtl nowhere\nf 1 2 3\n";
    int calls[2] = { 0, 0 };
    ph_mesh_load_options opt;
    memset(&opt, 0, sizeof opt);
    opt.file_name = "t.obj";
    opt.mtl_resolve = mem_resolve;
    opt.mtl_release = mem_release;
    opt.mtl_user = calls;
    ph_mesh m;
    ph_error err = { 0 };
    CHECK_EQ_INT(ph_mesh_load_obj_memory(src, strlen(src), &opt, &m, &err), PH_OK);
    CHECK_EQ_INT(calls[0], 2);
    CHECK_EQ_INT(calls[1], 1); /* released once, for the one found */
    CHECK_EQ_INT(m.material_count, 4);
    CHECK(strcmp(m.materials[0].name, "grey") == 0);
    CHECK(strcmp(m.materials[1].name, "red") == 0);
    CHECK(strcmp(m.materials[2].name, "spectral") == 0);
    CHECK(strcmp(m.materials[3].name, "nowhere") == 0);
    CHECK_NEAR(m.materials[0].kd[2], 0.5, 0);
    CHECK_EQ_INT(m.face_material[0], PH_INDEX_NONE);
    CHECK_EQ_INT(m.face_material[1], 0);
    CHECK_EQ_INT(m.face_material[2], 1);
    CHECK_EQ_INT(m.face_material[3], 3);
    CHECK(m.face_colors != NULL);
    CHECK_NEAR(m.face_colors[0], PH_MESH_DEFAULT_COLOR, 0);
    CHECK_NEAR(m.face_colors[3 + 1], 0.5, 0);
    CHECK_NEAR(m.face_colors[6 + 0], 1.0, 0);
    CHECK_NEAR(m.face_colors[6 + 1], 0.0, 0);
    CHECK_NEAR(m.face_colors[9 + 2], PH_MESH_DEFAULT_COLOR, 0);
    ph_mesh_destroy(&m);
}

/* Vertex colours after x y z; vertices without them get the default. */
static void test_vertex_colors(void)
{
    const char *src = "v 0 0 0\nv 1 0 0 1 0 0\nv 0 1 0 0 0.25 1\nv 0 0 1 1.0\nf 1 2 3 4\n";
    ph_mesh m;
    ph_error err;
    CHECK_EQ_INT(load_obj(src, &m, &err), PH_OK);
    CHECK(m.vertex_colors != NULL);
    CHECK_NEAR(m.vertex_colors[0], PH_MESH_DEFAULT_COLOR, 0);
    CHECK_NEAR(m.vertex_colors[3], 1.0, 0);
    CHECK_NEAR(m.vertex_colors[4], 0.0, 0);
    CHECK_NEAR(m.vertex_colors[7], 0.25, 0);
    CHECK_NEAR(m.vertex_colors[9], PH_MESH_DEFAULT_COLOR, 0); /* x y z w: no colour */
    CHECK_NEAR(m.positions[11], 1.0, 0);
    ph_mesh_destroy(&m);
}

/* Continuations, comments, CRLF, blank lines, a BOM and skipped statements. */
static void test_lexical(void)
{
    const char *src = "\xEF\xBB\xBF# header\r\n"
                      "\r\n"
                      "mtllib\r\n"
                      "s 1\r\nl 1 2\r\np 1\r\nvp 0.5\r\ncstype bezier\r\n"
                      "v 0 0 0 # inline comment\r\n"
                      "v 1 \\\r\n 0 0\r\n"
                      "v 0 1 0\r\n"
                      "v 1 1 0\r\n"
                      "f 1 2 \\\n   4 3\r\n"
                      "   \t\r\n"
                      "f 1 2 3";
    ph_mesh m;
    ph_error err;
    CHECK_EQ_INT(load_obj(src, &m, &err), PH_OK);
    CHECK_EQ_INT(m.vertex_count, 4);
    CHECK_NEAR(m.positions[3], 1.0, 0);
    CHECK_EQ_INT(m.face_count, 2);
    CHECK_EQ_INT(FACE_DEGREE(m, 0), 4);
    CHECK_EQ_INT(m.corner_vertex[2], 3);
    ph_mesh_destroy(&m);
}

/* NaN and infinity are values (the scene decides what to do with them), and
 * vt/vn that no face uses are not kept. */
static void test_special_numbers(void)
{
    const char *src = "v nan inf -Infinity\nv 1e3 -2.5E-1 +.5\nv 3. 0 0\nvn 0 0 1\nvt 1\n"
                      "f 1 2 3\n";
    ph_mesh m;
    ph_error err;
    CHECK_EQ_INT(load_obj(src, &m, &err), PH_OK);
    CHECK(isnan(m.positions[0]));
    CHECK(isinf(m.positions[1]) && m.positions[1] > 0);
    CHECK(isinf(m.positions[2]) && m.positions[2] < 0);
    CHECK_NEAR(m.positions[3], 1000.0, 0);
    CHECK_NEAR(m.positions[4], -0.25, 0);
    CHECK_NEAR(m.positions[5], 0.5, 0);
    CHECK_NEAR(m.positions[6], 3.0, 0);
    CHECK(!m.normals && m.normal_count == 0 && !m.uvs && m.uv_count == 0);
    ph_mesh_destroy(&m);
}

/* An empty file and one with only comments are empty meshes. */
static void test_empty(void)
{
    ph_mesh m;
    ph_error err;
    CHECK_EQ_INT(load_obj("", &m, &err), PH_OK);
    CHECK_EQ_INT(m.vertex_count + m.face_count, 0);
    CHECK_EQ_INT(ph_mesh_validate(&m, &err), PH_OK);
    ph_mesh_destroy(&m);
    CHECK_EQ_INT(load_obj("# nothing\n\n", &m, &err), PH_OK);
    ph_mesh_destroy(&m);
}

/* Each malformed input names the file, the line and the problem. */
static void test_errors(void)
{
    loader_fn f = ph_mesh_load_obj_memory;
    expect_error(f, "v 0 0 0\nv 1 0 0\nf 1 2 57\n", PH_ERROR_PARSE,
                 "t.in:3: face index 57 out of range (2 vertices)");
    expect_error(f, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n", PH_ERROR_PARSE,
                 "t.in:4: face index -4 out of range (3 vertices)");
    expect_error(f, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", PH_ERROR_PARSE,
                 "t.in:4: face index 0 is invalid");
    expect_error(f, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/2 2/1 3/1\n", PH_ERROR_PARSE,
                 "t.in:5: texture coordinate index 2 out of range (1 texture coordinates)");
    expect_error(f, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//1 2//1 3//1\n", PH_ERROR_PARSE,
                 "t.in:4: normal index 1 out of range (0 normals)");
    expect_error(f, "v 0 0 0\nv 1 0 0\n\nf 1 2\n", PH_ERROR_PARSE,
                 "t.in:4: face with 2 vertices (at least 3 needed)");
    expect_error(f, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf\n", PH_ERROR_PARSE, "t.in:4: face with 0");
    expect_error(f, "v 0 0 0\nv 1 0\n", PH_ERROR_PARSE, "t.in:2: 'v' needs 3 numbers");
    expect_error(f, "v 0 0 0\nv 1 0 0x\n", PH_ERROR_PARSE, "t.in:2: malformed number '0x'");
    expect_error(f, "v 0 0 0\nv 1.2.3 0 0\n", PH_ERROR_PARSE, "malformed number '1.2.3'");
    expect_error(f, "v 0 0 0\nv 1e 0 0\n", PH_ERROR_PARSE, "malformed number '1e'");
    expect_error(f, "v 1 2 3\nv 1 2 3\nv 1 2 3\nf 1/1/1/1 2 3\n", PH_ERROR_PARSE,
                 "t.in:4: malformed face corner '1/1/1/1'");
    expect_error(f, "v 1 2 3\nv 1 2 3\nv 1 2 3\nf 1/ 2 3\n", PH_ERROR_PARSE,
                 "malformed face corner '1/'");
    expect_error(f, "v 1 2 3\nv 1 2 3\nv 1 2 3\nf 1 2 3x\n", PH_ERROR_PARSE,
                 "malformed face index '3x'");
    expect_error(f, "v 1 2 3\nv 1 2 3\nv 1 2 3\nf 1 2 99999999999999999999\n", PH_ERROR_PARSE,
                 "malformed face index");
    expect_error(f, "vn 1 2\n", PH_ERROR_PARSE, "t.in:1: 'vn' needs 3 numbers, got 2");
    expect_error(f, "vt\n", PH_ERROR_PARSE, "'vt' needs 1 to 3 numbers");
    expect_error(f, "usemtl\n", PH_ERROR_PARSE, "t.in:1: 'usemtl' without a name");
    /* A continued face is reported at the line where it starts. */
    expect_error(f, "v 0 0 0\nv 1 0 0\nf 1 \\\n 2\n", PH_ERROR_PARSE, "t.in:3: face with 2");
}

static const char *bad_mtl = "newmtl a\nKd 1 0 0\nKd 1 x 0\n";

static const void *bad_resolve(void *user, const char *name, size_t *size)
{
    (void)user;
    (void)name;
    *size = strlen(bad_mtl);
    return bad_mtl;
}

/* An error inside a material library names the library and its line. */
static void test_mtl_errors(void)
{
    const char *src = "mtllib bad.mtl\nv 0 0 0\n";
    ph_mesh_load_options opt;
    memset(&opt, 0, sizeof opt);
    opt.file_name = "t.obj";
    opt.mtl_resolve = bad_resolve;
    ph_mesh m;
    ph_error err = { 0 };
    char buf[600];
    CHECK_EQ_INT(ph_mesh_load_obj_memory(src, strlen(src), &opt, &m, &err), PH_ERROR_PARSE);
    CHECK_STR_CONTAINS(ph_error_format(&err, buf, sizeof buf), "bad.mtl:3: malformed number 'x'");
    CHECK(mesh_is_zero(&m));
}

/* A cube with a material library from tests/data, read by path, libraries
 * resolved next to the OBJ; and an upper-case extension. */
static void test_file(void)
{
    ph_mesh m;
    ph_error err = { 0 };
    char buf[600];
    ph_status st = ph_mesh_load_file(PH_TEST_DATA_DIR "/cube.obj", NULL, &m, &err);
    CHECK_EQ_INT(st, PH_OK);
    if (st != PH_OK) {
        fprintf(stderr, "%s\n", ph_error_format(&err, buf, sizeof buf));
        return;
    }
    CHECK_EQ_INT(m.vertex_count, 8);
    CHECK_EQ_INT(m.face_count, 6);
    CHECK_EQ_INT(m.corner_count, 24);
    CHECK_EQ_INT(m.material_count, 2);
    CHECK_EQ_INT(m.group_count, 1);
    CHECK_EQ_INT(m.normal_count, 6);
    CHECK_EQ_INT(m.uv_count, 4);
    CHECK(strcmp(m.materials[1].name, "blue") == 0);
    CHECK_NEAR(m.face_colors[3 * 5 + 2], 1.0, 0); /* the last face is blue */
    CHECK_NEAR(m.face_colors[3 * 5 + 0], 0.0, 0);
    CHECK_NEAR(m.face_colors[0], 0.8, 1e-7);       /* the first is white-ish */
    CHECK_EQ_INT(ph_mesh_validate(&m, &err), PH_OK);
    ph_mesh_destroy(&m);

    CHECK_EQ_INT(ph_mesh_load_file(PH_TEST_DATA_DIR "/quads.OBJ", NULL, &m, &err), PH_OK);
    CHECK_EQ_INT(m.face_count, 4);
    CHECK_EQ_INT(FACE_DEGREE(m, 0), 4);
    ph_mesh_destroy(&m);
}

/* Every allocation may fail: a clean out-of-memory error, nothing leaked, and
 * the sizes passed to free match; with a material library in the way. */
static void test_alloc_sweep(void)
{
    const char *src = "mtllib lib.mtl\nv 0 0 0\nv 1 0 0 1 0 0\nv 0 1 0\nv 1 1 1\n"
                      "vt 0 0\nvn 0 0 1\no thing\nusemtl red\nf 1/1/1 2/1/1 3/1/1 4/1/1\n"
                      "g other\nf 1 2 3\n";
    int calls[2] = { 0, 0 };
    ph_mesh_load_options opt;
    memset(&opt, 0, sizeof opt);
    opt.mtl_resolve = mem_resolve;
    opt.mtl_release = mem_release;
    opt.mtl_user = calls;
    long points = alloc_sweep(ph_mesh_load_obj_memory, src, strlen(src), &opt);
    CHECK(points > 20);
    CHECK_EQ_INT(calls[0], calls[1]); /* every library handed out was released */
    /* and the same for reading a file with its library */
    ph_mesh_load_options fopt;
    memset(&fopt, 0, sizeof fopt);
    for (int with_realloc = 0; with_realloc < 2; with_realloc++)
        for (long k = 1; k < 10000; k++) {
            counting_alloc c = { 0, k, 0, 0, 0 };
            fopt.allocator = ca_hooks(&c, with_realloc);
            ph_mesh m;
            ph_error err = { 0 };
            ph_status st = ph_mesh_load_file(PH_TEST_DATA_DIR "/cube.obj", &fopt, &m, &err);
            if (st == PH_OK) {
                CHECK_NEAR(m.face_colors[3 * 5 + 2], 1.0, 0); /* the library was read, not lost */
                CHECK_NEAR(m.face_colors[3 * 5 + 0], 0.0, 0);
                ph_mesh_destroy(&m);
                CHECK_EQ_INT(c.live, 0);
                break;
            }
            /* A library lost to a failed allocation fails the load too. */
            CHECK_EQ_INT(st, PH_ERROR_OUT_OF_MEMORY);
            CHECK_EQ_INT(c.live, 0);
            CHECK_EQ_INT(c.bad_sizes, 0);
            if (c.live != 0)
                break;
        }
}

/* Argument rules: NULL out, NULL data with a size, a half-set allocator. */
static void test_arguments(void)
{
    ph_mesh m;
    ph_error err = { 0 };
    CHECK_EQ_INT(ph_mesh_load_obj_memory("v 0 0 0", 7, NULL, NULL, &err),
                 PH_ERROR_INVALID_ARGUMENT);
    CHECK_EQ_INT(ph_mesh_load_obj_memory(NULL, 3, NULL, &m, &err), PH_ERROR_INVALID_ARGUMENT);
    CHECK(mesh_is_zero(&m));
    CHECK_EQ_INT(ph_mesh_load_obj_memory(NULL, 0, NULL, &m, NULL), PH_OK);
    ph_mesh_destroy(&m);
    ph_mesh_load_options opt;
    memset(&opt, 0, sizeof opt);
    opt.allocator.alloc_fn = ca_alloc;
    CHECK_EQ_INT(ph_mesh_load_obj_memory("", 0, &opt, &m, &err), PH_ERROR_INVALID_ARGUMENT);
    CHECK_STR_CONTAINS(err.message, "free_fn");
    ph_mesh_destroy(NULL);
}

int main(void)
{
    RUN(test_corner_forms);
    RUN(test_relative_indices);
    RUN(test_groups);
    RUN(test_materials);
    RUN(test_vertex_colors);
    RUN(test_lexical);
    RUN(test_special_numbers);
    RUN(test_empty);
    RUN(test_errors);
    RUN(test_mtl_errors);
    RUN(test_file);
    RUN(test_alloc_sweep);
    RUN(test_arguments);
    return test_report();
}
