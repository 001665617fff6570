/*
 * polyhit/image.h - writing (and, for PNG, reading back) pictures.
 *
 * Pixels are linear RGB floats, 3 a pixel, rows from top to bottom. Writers
 * convert to the file's encoding: PNG 8-bit sRGB or 16-bit linear with gAMA 1.0
 * (libpng's simplified API, which viewers decode correctly), binary PPM
 * (P6, 8-bit sRGB) and PFM (linear 32-bit floats, as the format defines, rows
 * bottom to top). Values are clamped to [0, 1] for PNG and PPM; NaN becomes 0.
 * Files are written under a temporary name and renamed into place.
 */
#ifndef POLYHIT_IMAGE_H
#define POLYHIT_IMAGE_H

#include "core.h"

#ifdef __cplusplus
extern "C" {
#endif

#define PH_IMAGE_MAX_SIDE 65536u /* largest width or height accepted */

typedef enum ph_image_format {
    PH_IMAGE_AUTO = 0, /* from the file name: .png, .ppm, .pfm (case-insensitive) */
    PH_IMAGE_PNG,      /* PNG, sRGB; 8 bits a channel unless 16 is asked for */
    PH_IMAGE_PPM,      /* binary PPM (P6), 8-bit sRGB */
    PH_IMAGE_PFM       /* PFM, linear float */
} ph_image_format;

/* The format PH_IMAGE_AUTO picks for a name, or PH_IMAGE_AUTO when the
 * extension is none of the three. */
PH_API ph_image_format ph_image_format_for_name(const char *name);

/* The sRGB transfer function (IEC 61966-2-1) of a linear value in [0, 1]. */
PH_API float ph_linear_to_srgb(float linear);

/* Writes a width x height image. bits is 8 or 16 (PNG only; 0 means 8).
 * Returns PH_OK, PH_ERROR_INVALID_ARGUMENT (NULL pixels, zero or too large
 * size, unknown extension, bits not 8/16), PH_ERROR_UNSUPPORTED (PNG without
 * libpng), PH_ERROR_IO or PH_ERROR_OUT_OF_MEMORY. */
PH_API ph_status ph_image_write(const char *path, ph_image_format format, const float *rgb,
                                uint32_t width, uint32_t height, int bits, ph_error *err);

/* Reads an 8- or 16-bit PNG (any colour type; converted to RGB) into linear
 * floats allocated with alloc (NULL: malloc; free with ph_array_free using
 * width * height * 3 * sizeof(float) bytes). For tests and tools. */
PH_API ph_status ph_image_read_png(const char *path, const ph_allocator *alloc, float **rgb,
                                   uint32_t *width, uint32_t *height, ph_error *err);

#ifdef __cplusplus
}
#endif

#endif /* POLYHIT_IMAGE_H */
