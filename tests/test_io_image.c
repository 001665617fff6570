/*
 * test_io_image.c - image writers: PNG (8-bit sRGB, 16-bit linear) reads back
 * within quantisation error, PPM and PFM have their headers and row order,
 * bad arguments fail clearly and leave no file.
 */
#define _POSIX_C_SOURCE 200809L
#include "test.h"

#include <polyhit/polyhit.h>
#include <polyhit/image.h>

#include <sys/stat.h>
#include <unistd.h>

static char dir[256];
static const char *path(const char *name)
{
    static char b[512];
    snprintf(b, sizeof b, "%s/%s", dir, name);
    return b;
}

static void gradient(float *rgb, uint32_t w, uint32_t h)
{
    for (uint32_t y = 0; y < h; y++)
        for (uint32_t x = 0; x < w; x++) {
            float *p = rgb + 3 * ((size_t)y * w + x);
            p[0] = (float)x / (float)(w - 1);
            p[1] = (float)y / (float)(h - 1);
            p[2] = 0.5f;
        }
}

/* sRGB encoding: the standard's fixed points and monotonicity. */
static void test_srgb(void)
{
    CHECK_NEAR(ph_linear_to_srgb(0.0f), 0.0, 0);
    CHECK_NEAR(ph_linear_to_srgb(1.0f), 1.0, 0);
    CHECK_NEAR(ph_linear_to_srgb(0.5f), 0.7353569, 1e-5);
    CHECK_NEAR(ph_linear_to_srgb(0.002f), 0.02584, 1e-5);
    CHECK_NEAR(ph_linear_to_srgb(NAN), 0.0, 0);
    CHECK_NEAR(ph_linear_to_srgb(7.0f), 1.0, 0);
    float prev = -1;
    int mono = 1;
    for (int i = 0; i <= 1000; i++) {
        float s = ph_linear_to_srgb((float)i / 1000.0f);
        mono &= s >= prev;
        prev = s;
    }
    CHECK(mono);
}

/* PNG round trip: 8-bit within one sRGB step, 16-bit within 1/65535. */
static void test_png_round_trip(void)
{
    enum { W = 37, H = 21 };
    float rgb[W * H * 3];
    gradient(rgb, W, H);
    for (int bits = 8; bits <= 16; bits += 8) {
        ph_error err = { 0 };
        CHECK_EQ_INT(ph_image_write(path("g.png"), PH_IMAGE_AUTO, rgb, W, H, bits, &err), PH_OK);
        float *back = NULL;
        uint32_t w = 0, h = 0;
        CHECK_EQ_INT(ph_image_read_png(path("g.png"), NULL, &back, &w, &h, &err), PH_OK);
        CHECK(w == W && h == H);
        double worst = 0;
        for (size_t i = 0; back && i < W * H * 3; i++) {
            /* compare in the encoded domain for 8 bits, linear for 16 */
            double a = bits == 8 ? ph_linear_to_srgb(rgb[i]) : rgb[i];
            double b = bits == 8 ? ph_linear_to_srgb(back[i]) : back[i];
            if (fabs(a - b) > worst) worst = fabs(a - b);
        }
        CHECK(worst <= (bits == 8 ? 0.6 / 255.0 : 0.6 / 65535.0));
        ph_array_free(NULL, back, (size_t)w * h * 3 * sizeof(float));
    }
}

/* PPM: P6 header, top row first. PFM: PF header, scale -1, bottom row first. */
static void test_ppm_pfm(void)
{
    enum { W = 4, H = 3 };
    float rgb[W * H * 3];
    gradient(rgb, W, H);
    CHECK_EQ_INT(ph_image_write(path("g.ppm"), PH_IMAGE_AUTO, rgb, W, H, 0, NULL), PH_OK);
    CHECK_EQ_INT(ph_image_write(path("g.PFM"), PH_IMAGE_AUTO, rgb, W, H, 0, NULL), PH_OK);
    FILE *f = fopen(path("g.ppm"), "rb");
    char hdr[16] = { 0 };
    CHECK(f && fread(hdr, 1, 11, f) == 11 && !memcmp(hdr, "P6\n4 3\n255\n", 11));
    unsigned char px[3];
    CHECK(f && fread(px, 1, 3, f) == 3 && px[0] == 0 && px[1] == 0 && px[2] == 188);
    if (f) fclose(f);
    f = fopen(path("g.PFM"), "rb");
    char h2[16] = { 0 };
    CHECK(f && fread(h2, 1, 10, f) == 10 && !memcmp(h2, "PF\n4 3\n-1\n", 10));
    float first[3];
    /* first stored row is the bottom one: y = H-1, so green = 1 */
    CHECK(f && fread(first, 4, 3, f) == 3 && first[0] == 0.0f && first[1] == 1.0f && first[2] == 0.5f);
    if (f) fclose(f);
}

/* Bad arguments are errors with a message, and no file appears. */
static void test_errors(void)
{
    float rgb[12] = { 0 };
    ph_error err = { 0 };
    CHECK_EQ_INT(ph_image_write(path("x.bmp"), PH_IMAGE_AUTO, rgb, 2, 2, 0, &err), PH_ERROR_INVALID_ARGUMENT);
    CHECK_STR_CONTAINS(err.message, ".png, .ppm or .pfm");
    CHECK_EQ_INT(ph_image_write(path("x.png"), PH_IMAGE_AUTO, rgb, 0, 2, 0, &err), PH_ERROR_INVALID_ARGUMENT);
    CHECK_EQ_INT(ph_image_write(path("x.png"), PH_IMAGE_AUTO, rgb, 2, 2, 12, &err), PH_ERROR_INVALID_ARGUMENT);
    CHECK_EQ_INT(ph_image_write(path("x.ppm"), PH_IMAGE_AUTO, rgb, 2, 2, 16, &err), PH_ERROR_INVALID_ARGUMENT);
    CHECK_EQ_INT(ph_image_write(dir, PH_IMAGE_PNG, rgb, 2, 2, 0, &err), PH_ERROR_IO);
    CHECK_EQ_INT(ph_image_write(path("x.png"), PH_IMAGE_AUTO, NULL, 2, 2, 0, &err), PH_ERROR_INVALID_ARGUMENT);
    struct stat st;
    CHECK(stat(path("x.png"), &st) != 0);
    float *back = NULL;
    uint32_t w, h;
    CHECK_EQ_INT(ph_image_read_png(path("missing.png"), NULL, &back, &w, &h, &err), PH_ERROR_IO);
    FILE *f = fopen(path("notpng.png"), "wb");
    fputs("not a png", f);
    fclose(f);
    CHECK(ph_image_read_png(path("notpng.png"), NULL, &back, &w, &h, &err) != PH_OK);
    CHECK(back == NULL);
}

int main(void)
{
    snprintf(dir, sizeof dir, "/tmp/ph_test_image_XXXXXX");
    if (!mkdtemp(dir)) return 1;
    RUN(test_srgb);
    RUN(test_png_round_trip);
    RUN(test_ppm_pfm);
    RUN(test_errors);
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    if (system(cmd) != 0) return 1;
    return test_report();
}
