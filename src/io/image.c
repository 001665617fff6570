/*
 * image.c - PNG (libpng's simplified API, png.h since 1.6), binary PPM (P6,
 * netpbm) and PFM (Debevec's portable float map: "PF\n", "w h\n", "-1\n" for
 * little-endian, then rows bottom to top) writers. sRGB encoding per
 * IEC 61966-2-1.
 */
#include "polyhit/image.h"
#include "polyhit/rays.h"

#include "core/internal.h"
#include "io/file.h"

#include <ctype.h>
#include <math.h>
#include <string.h>

#ifdef PH_HAVE_PNG
#  include <png.h>
#endif

static bool ends_with(const char *s, const char *ext)
{
    size_t n = strlen(s), m = strlen(ext);
    if (n < m)
        return false;
    for (size_t i = 0; i < m; i++)
        if (tolower((unsigned char)s[n - m + i]) != ext[i])
            return false;
    return true;
}

ph_image_format ph_image_format_for_name(const char *name)
{
    if (!name)
        return PH_IMAGE_AUTO;
    if (ends_with(name, ".png")) return PH_IMAGE_PNG;
    if (ends_with(name, ".ppm")) return PH_IMAGE_PPM;
    if (ends_with(name, ".pfm")) return PH_IMAGE_PFM;
    return PH_IMAGE_AUTO;
}

float ph_linear_to_srgb(float x)
{
    if (!(x > 0.0f)) return 0.0f; /* also NaN */
    if (x >= 1.0f) return 1.0f;
    return x <= 0.0031308f ? 12.92f * x : 1.055f * powf(x, 1.0f / 2.4f) - 0.055f;
}

static float srgb_to_linear(float s)
{
    return s <= 0.04045f ? s / 12.92f : powf((s + 0.055f) / 1.055f, 2.4f);
}

static uint16_t quantize(float linear, float maxval)
{
    return (uint16_t)(ph_linear_to_srgb(linear) * maxval + 0.5f);
}

static ph_status write_ppm(FILE *f, const float *rgb, uint32_t w, uint32_t h)
{
    fprintf(f, "P6\n%u %u\n255\n", (unsigned)w, (unsigned)h);
    unsigned char row[3 * 4096];
    for (uint32_t y = 0; y < h; y++) {
        const float *src = rgb + (size_t)y * w * 3;
        for (size_t x0 = 0; x0 < w; x0 += 4096) {
            size_t n = w - x0 < 4096 ? w - x0 : 4096;
            for (size_t i = 0; i < 3 * n; i++)
                row[i] = (unsigned char)quantize(src[3 * x0 + i], 255.0f);
            if (fwrite(row, 3, n, f) != n)
                return PH_ERROR_IO;
        }
    }
    return PH_OK;
}

static ph_status write_pfm(FILE *f, const float *rgb, uint32_t w, uint32_t h)
{
    fprintf(f, "PF\n%u %u\n-1\n", (unsigned)w, (unsigned)h);
    float row[3 * 1024];
    for (uint32_t yy = 0; yy < h; yy++) {
        const float *src = rgb + (size_t)(h - 1 - yy) * w * 3; /* PFM rows run bottom to top */
        for (size_t x0 = 0; x0 < w; x0 += 1024) {
            size_t n = w - x0 < 1024 ? w - x0 : 1024;
            for (size_t i = 0; i < 3 * n; i++) {
                float v = src[3 * x0 + i];
                row[i] = isnan(v) ? 0.0f : v;
            }
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
            for (size_t i = 0; i < 3 * n; i++) {
                unsigned char *b = (unsigned char *)&row[i], t;
                t = b[0]; b[0] = b[3]; b[3] = t; t = b[1]; b[1] = b[2]; b[2] = t;
            }
#endif
            if (fwrite(row, 12, n, f) != n)
                return PH_ERROR_IO;
        }
    }
    return PH_OK;
}

#ifdef PH_HAVE_PNG
static ph_status write_png(FILE *f, const float *rgb, uint32_t w, uint32_t h, int bits,
                           ph_error *err)
{
    png_image img;
    memset(&img, 0, sizeof img);
    img.version = PNG_IMAGE_VERSION;
    img.width = w;
    img.height = h;
    img.format = bits == 16 ? PNG_FORMAT_LINEAR_RGB : PNG_FORMAT_RGB;
    /* libpng's simplified writer stores 16-bit data as linear values with
     * gAMA 1.0 (PNG_FORMAT_LINEAR_RGB); 8-bit data is sRGB-encoded here. */
    size_t bytes_per = bits == 16 ? 2 : 1;
    size_t row_bytes = (size_t)w * 3 * bytes_per, total;
    if (!ph__mul_size(row_bytes, h, &total))
        return ph__error_set(err, PH_ERROR_LIMIT, "image too large");
    void *buf = ph__alloc(NULL, total);
    if (!buf)
        return ph__error_set(err, PH_ERROR_OUT_OF_MEMORY, "out of memory for a %ux%u image",
                             (unsigned)w, (unsigned)h);
    size_t n = (size_t)w * h * 3;
    if (bits == 16) {
        uint16_t *p = buf;
        for (size_t i = 0; i < n; i++) {
            float v = rgb[i];
            v = !(v > 0.0f) ? 0.0f : v > 1.0f ? 1.0f : v;
            p[i] = (uint16_t)(v * 65535.0f + 0.5f);
        }
    } else {
        uint8_t *p = buf;
        for (size_t i = 0; i < n; i++)
            p[i] = (uint8_t)quantize(rgb[i], 255.0f);
    }
    int ok = png_image_write_to_stdio(&img, f, 0, buf, 0, NULL);
    ph__free(NULL, buf, total);
    if (!ok)
        return ph__error_set(err, PH_ERROR_IO, "PNG encoder failed: %s", img.message);
    return PH_OK;
}
#endif

ph_status ph_image_write(const char *path, ph_image_format format, const float *rgb,
                         uint32_t width, uint32_t height, int bits, ph_error *err)
{
    if (!path || !rgb)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "ph_image_write: NULL argument");
    if (format == PH_IMAGE_AUTO)
        format = ph_image_format_for_name(path);
    if (format == PH_IMAGE_AUTO) {
        return ph__error_at(err, PH_ERROR_INVALID_ARGUMENT, path, 0, 0, PH__NO_OFFSET,
                           "unknown image type: the name must end in .png, .ppm or .pfm");
    }
    if (width == 0 || height == 0 || width > PH_IMAGE_MAX_SIDE || height > PH_IMAGE_MAX_SIDE)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "image size %ux%u is not in 1..%u",
                             (unsigned)width, (unsigned)height, PH_IMAGE_MAX_SIDE);
    if (bits == 0)
        bits = 8;
    if (bits != 8 && bits != 16)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "bits must be 8 or 16, not %d", bits);
    if (bits == 16 && format != PH_IMAGE_PNG)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "16 bits a channel needs PNG");
#ifndef PH_HAVE_PNG
    if (format == PH_IMAGE_PNG)
        return ph__error_set(err, PH_ERROR_UNSUPPORTED, "polyhit was built without libpng");
#endif
    ph_atomic_file af;
    ph_status st = ph__atomic_open(&af, path, err);
    if (st != PH_OK)
        return st;
    switch (format) {
    case PH_IMAGE_PPM: st = write_ppm(af.f, rgb, width, height); break;
    case PH_IMAGE_PFM: st = write_pfm(af.f, rgb, width, height); break;
#ifdef PH_HAVE_PNG
    case PH_IMAGE_PNG: st = write_png(af.f, rgb, width, height, bits, err); break;
#endif
    default: st = PH_ERROR_UNSUPPORTED; break;
    }
    if (st != PH_OK) {
        ph__atomic_abort(&af);
        if (st == PH_ERROR_IO && format != PH_IMAGE_PNG) /* the PNG writer names its error */
            ph__error_set(err, st, "write failed");
        ph__error_where(err, path, 0, 0, PH__NO_OFFSET);
        return st;
    }
    return ph__atomic_commit(&af, err);
}

ph_status ph_image_read_png(const char *path, const ph_allocator *alloc, float **rgb,
                            uint32_t *width, uint32_t *height, ph_error *err)
{
    if (!path || !rgb || !width || !height)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "ph_image_read_png: NULL argument");
    *rgb = NULL;
    *width = *height = 0;
#ifndef PH_HAVE_PNG
    (void)alloc;
    return ph__error_set(err, PH_ERROR_UNSUPPORTED, "polyhit was built without libpng");
#else
    png_image img;
    memset(&img, 0, sizeof img);
    img.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&img, path))
        return ph__error_at(err, PH_ERROR_IO, path, 0, 0, PH__NO_OFFSET, "cannot read PNG: %s",
                            img.message);
    const bool wide = (img.format & PNG_FORMAT_FLAG_LINEAR) != 0;
    img.format = wide ? PNG_FORMAT_LINEAR_RGB : PNG_FORMAT_RGB;
    size_t n, bytes;
    if (!ph__mul_size((size_t)img.width * img.height, 3, &n) ||
        !ph__mul_size(n, wide ? 2 : 1, &bytes)) {
        png_image_free(&img);
        return ph__error_at(err, PH_ERROR_LIMIT, path, 0, 0, PH__NO_OFFSET, "PNG too large");
    }
    void *buf = ph__alloc(alloc, bytes);
    float *out = ph__alloc_array(alloc, n, sizeof(float));
    if (!buf || !out) {
        ph__free(alloc, buf, bytes);
        ph__free(alloc, out, n * sizeof(float));
        png_image_free(&img);
        return ph__error_at(err, PH_ERROR_OUT_OF_MEMORY, path, 0, 0, PH__NO_OFFSET,
                            "out of memory reading PNG");
    }
    if (!png_image_finish_read(&img, NULL, buf, 0, NULL)) {
        ph__free(alloc, buf, bytes);
        ph__free(alloc, out, n * sizeof(float));
        return ph__error_at(err, PH_ERROR_PARSE, path, 0, 0, PH__NO_OFFSET, "bad PNG: %s",
                            img.message);
    }
    for (size_t i = 0; i < n; i++)
        out[i] = wide ? ((uint16_t *)buf)[i] / 65535.0f : srgb_to_linear(((uint8_t *)buf)[i] / 255.0f);
    ph__free(alloc, buf, bytes);
    *rgb = out;
    *width = img.width;
    *height = img.height;
    return PH_OK;
#endif
}
