/* Texture decoding (geo/image.h): PNGs written here with libpng in every
 * colour type and bit depth decode to exactly the RGBA8 texels computed from
 * the samples written; a flat-coloured JPEG decodes within the codec's
 * tolerance; truncated, mislabelled, 0x0 and absurdly sized files fail
 * cleanly, with no image handed out. */
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geo/image.h"
#include "testutil.h"

#if defined(GEO_HAVE_PNG)
#include <png.h>
#include <zlib.h>
#endif
#if defined(GEO_HAVE_JPEG)
#include <jpeglib.h>
#endif

typedef struct bytes {
    unsigned char *data;
    size_t size, cap;
} bytes;

static void bytes_put(bytes *b, const void *p, size_t n)
{
    if (b->size + n > b->cap) {
        b->cap = (b->size + n) * 2 + 64;
        b->data = realloc(b->data, b->cap);
        assert_non_null(b->data);
    }
    memcpy(b->data + b->size, p, n);
    b->size += n;
}

#if defined(GEO_HAVE_PNG)

static void png_put(png_structp png, png_bytep data, size_t n) { bytes_put(png_get_io_ptr(png), data, n); }
static void png_nop_flush(png_structp png) { (void)png; }

enum { W = 13, H = 7 };

/* The sample written at (x, y, channel) for a depth: a pattern touching
 * the extremes and the values between. */
static unsigned sample(unsigned x, unsigned y, unsigned c, int depth)
{
    unsigned max = (1u << depth) - 1u;
    unsigned v = (x * 37u + y * 101u + c * 53u) * (depth == 16 ? 4099u : 1u);
    if ((x + y + c) % 5 == 0)
        return max;
    if ((x * 3 + y + c) % 7 == 0)
        return 0;
    return v % (max + 1u);
}

/* A sample of `depth` bits to 8: libpng's expansion of low depths replicates
 * the bits (exactly v * 255 / max), 16 bits are scaled with rounding. */
static unsigned to8(unsigned v, int depth)
{
    if (depth == 16)
        return (unsigned)floor(v * 255.0 / 65535.0 + 0.5);
    return v * 255u / ((1u << depth) - 1u);
}

typedef struct png_case {
    int color, depth;
    bool trns, interlace, linear_gamma, srgb_chunk;
} png_case;

/* Writes the case's PNG to *out and its expected RGBA8 texels to rgba. */
static void make_png(const png_case *pc, bytes *out, unsigned char rgba[H][W][4])
{
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    png_infop info = png_create_info_struct(png);
    assert_non_null(info);
    if (setjmp(png_jmpbuf(png)))
        fail_msg("libpng failed writing the test image");
    png_set_write_fn(png, out, png_put, png_nop_flush);
    png_set_IHDR(png, info, W, H, pc->depth, pc->color, pc->interlace ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    unsigned entries = pc->color == PNG_COLOR_TYPE_PALETTE ? 1u << pc->depth : 0;
    png_color palette[256];
    png_byte alpha[256];
    for (unsigned i = 0; i < entries; i++) {
        palette[i].red = (png_byte)(i * 41 + 3);
        palette[i].green = (png_byte)(255 - i * 7);
        palette[i].blue = (png_byte)(i * 113);
        alpha[i] = (png_byte)(i * 29 + 1);
    }
    if (entries)
        png_set_PLTE(png, info, palette, (int)entries);
    png_color_16 trans_colour = {0, 0, 0, 0, 0};
    if (pc->trns) {
        if (entries) {
            png_set_tRNS(png, info, alpha, (int)(entries > 5 ? 5 : entries), NULL); /* the rest opaque */
        } else {
            trans_colour.gray = (png_uint_16)sample(1, 0, 0, pc->depth);
            trans_colour.red = (png_uint_16)sample(1, 0, 0, pc->depth);
            trans_colour.green = (png_uint_16)sample(1, 0, 1, pc->depth);
            trans_colour.blue = (png_uint_16)sample(1, 0, 2, pc->depth);
            png_set_tRNS(png, info, NULL, 0, &trans_colour);
        }
    }
    if (pc->linear_gamma)
        png_set_gAMA_fixed(png, info, 100000);
    if (pc->srgb_chunk)
        png_set_sRGB(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
    png_write_info(png, info);
    unsigned channels = pc->color == PNG_COLOR_TYPE_GRAY || pc->color == PNG_COLOR_TYPE_PALETTE ? 1
                        : pc->color == PNG_COLOR_TYPE_GRAY_ALPHA                                  ? 2
                        : pc->color == PNG_COLOR_TYPE_RGB                                         ? 3
                                                                                                  : 4;
    static unsigned char rows[H][W * 8];
    memset(rows, 0, sizeof rows);
    for (unsigned y = 0; y < H; y++)
        for (unsigned x = 0; x < W; x++) {
            unsigned s[4];
            for (unsigned c = 0; c < channels; c++) {
                s[c] = sample(x, y, c, pc->depth);
                if (entries)
                    s[c] %= entries;
                if (pc->depth == 16) {
                    rows[y][(x * channels + c) * 2] = (unsigned char)(s[c] >> 8);
                    rows[y][(x * channels + c) * 2 + 1] = (unsigned char)s[c];
                } else if (pc->depth == 8) {
                    rows[y][x * channels + c] = (unsigned char)s[c];
                } else { /* packed, most significant bits first */
                    unsigned bit = x * (unsigned)pc->depth;
                    rows[y][bit / 8] |= (unsigned char)(s[c] << (8 - pc->depth - bit % 8));
                }
            }
            unsigned char *e = rgba[y][x];
            if (entries) {
                e[0] = palette[s[0]].red, e[1] = palette[s[0]].green, e[2] = palette[s[0]].blue;
                e[3] = pc->trns && s[0] < 5 ? alpha[s[0]] : 255;
            } else if (channels <= 2) {
                e[0] = e[1] = e[2] = (unsigned char)to8(s[0], pc->depth);
                e[3] = channels == 2 ? (unsigned char)to8(s[1], pc->depth)
                       : pc->trns && s[0] == trans_colour.gray ? 0
                                                              : 255;
            } else {
                for (int c = 0; c < 3; c++)
                    e[c] = (unsigned char)to8(s[c], pc->depth);
                bool keyed = pc->trns && s[0] == trans_colour.red && s[1] == trans_colour.green &&
                             s[2] == trans_colour.blue;
                e[3] = channels == 4 ? (unsigned char)to8(s[3], pc->depth) : keyed ? 0 : 255;
            }
        }
    png_bytep row_pointers[H];
    for (unsigned y = 0; y < H; y++)
        row_pointers[y] = rows[y];
    png_write_image(png, row_pointers);
    png_write_end(png, NULL);
    png_destroy_write_struct(&png, &info);
}

static void check_case(const png_case *pc)
{
    bytes b = {0};
    static unsigned char expect[H][W][4];
    make_png(pc, &b, expect);
    geo_image *im = NULL;
    geo_image_info info;
    assert_geo_ok(geo_image_decode(b.data, b.size, "case.png", NULL, &im, &info));
    assert_int_equal(im->width, W);
    assert_int_equal(im->height, H);
    assert_int_equal(im->channels, 4);
    assert_int_equal(im->type, GEO_PIXEL_U8);
    assert_int_equal(info.codec, GEO_IMAGE_CODEC_PNG);
    assert_int_equal(info.bit_depth, (uint32_t)pc->depth);
    assert_int_equal(info.palette, pc->color == PNG_COLOR_TYPE_PALETTE);
    assert_int_equal(info.srgb, !pc->linear_gamma);
    unsigned bad = 0;
    for (unsigned y = 0; y < H; y++) {
        const unsigned char *row = geo_image_row(im, y);
        for (unsigned x = 0; x < W; x++)
            for (int c = 0; c < 4; c++)
                if (row[4 * x + c] != expect[y][x][c]) {
                    if (bad++ < 4)
                        print_message("colour %d depth %d: texel (%u,%u)[%d] = %u, expected %u\n", pc->color,
                                      pc->depth, x, y, c, row[4 * x + c], expect[y][x][c]);
                }
    }
    assert_int_equal(bad, 0);
    geo_image_destroy(im);
    free(b.data);
}

static void test_png_every_type(void **state)
{
    (void)state;
    static const png_case cases[] = {
        {PNG_COLOR_TYPE_GRAY, 1, false, false, false, false},
        {PNG_COLOR_TYPE_GRAY, 2, false, false, false, false},
        {PNG_COLOR_TYPE_GRAY, 4, true, false, false, false},
        {PNG_COLOR_TYPE_GRAY, 8, false, false, false, false},
        {PNG_COLOR_TYPE_GRAY, 8, true, false, false, false},
        {PNG_COLOR_TYPE_GRAY, 16, false, false, false, false},
        {PNG_COLOR_TYPE_GRAY_ALPHA, 8, false, false, false, false},
        {PNG_COLOR_TYPE_GRAY_ALPHA, 16, false, false, false, false},
        {PNG_COLOR_TYPE_RGB, 8, false, false, false, true},
        {PNG_COLOR_TYPE_RGB, 8, true, false, false, false},
        {PNG_COLOR_TYPE_RGB, 8, false, true, false, false}, /* Adam7 interlaced */
        {PNG_COLOR_TYPE_RGB, 16, false, false, true, false}, /* declared linear */
        {PNG_COLOR_TYPE_RGB, 16, true, true, false, false},
        {PNG_COLOR_TYPE_RGBA, 8, false, false, false, false},
        {PNG_COLOR_TYPE_RGBA, 16, false, false, false, false},
        {PNG_COLOR_TYPE_RGBA, 16, false, true, false, false},
        {PNG_COLOR_TYPE_PALETTE, 1, false, false, false, false},
        {PNG_COLOR_TYPE_PALETTE, 2, true, false, false, false},
        {PNG_COLOR_TYPE_PALETTE, 4, false, false, false, false},
        {PNG_COLOR_TYPE_PALETTE, 8, true, false, false, false},
        {PNG_COLOR_TYPE_PALETTE, 8, false, true, false, false},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
        check_case(&cases[i]);
}

/* Every 16-bit value scales to round(v * 255 / 65535), as the contract says. */
static void test_png_16bit_rounding(void **state)
{
    (void)state;
    enum { SIDE = 256 };
    bytes b = {0};
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    png_infop info = png_create_info_struct(png);
    if (setjmp(png_jmpbuf(png)))
        fail();
    png_set_write_fn(png, &b, png_put, png_nop_flush);
    png_set_IHDR(png, info, SIDE, SIDE, 16, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    unsigned char row[SIDE * 2];
    for (unsigned y = 0; y < SIDE; y++) {
        for (unsigned x = 0; x < SIDE; x++) {
            unsigned v = y * SIDE + x;
            row[2 * x] = (unsigned char)(v >> 8), row[2 * x + 1] = (unsigned char)v;
        }
        png_write_row(png, row);
    }
    png_write_end(png, NULL);
    png_destroy_write_struct(&png, &info);
    geo_image *im;
    assert_geo_ok(geo_image_decode_png(b.data, b.size, "ramp.png", NULL, &im, NULL));
    unsigned bad = 0;
    for (unsigned y = 0; y < SIDE; y++) {
        const unsigned char *r = geo_image_row(im, y);
        for (unsigned x = 0; x < SIDE; x++)
            bad += r[4 * x] != to8(y * SIDE + x, 16) || r[4 * x + 3] != 255;
    }
    assert_int_equal(bad, 0);
    geo_image_destroy(im);
    free(b.data);
}

/* A chunk with its length and CRC, for hand-made headers. */
static void put_chunk(bytes *b, const char *type, const unsigned char *data, uint32_t n)
{
    unsigned char len[4] = {(unsigned char)(n >> 24), (unsigned char)(n >> 16), (unsigned char)(n >> 8),
                            (unsigned char)n};
    bytes_put(b, len, 4);
    size_t start = b->size;
    bytes_put(b, type, 4);
    if (n)
        bytes_put(b, data, n);
    uLong crc = crc32(0, b->data + start, (uInt)(n + 4));
    unsigned char c[4] = {(unsigned char)(crc >> 24), (unsigned char)(crc >> 16), (unsigned char)(crc >> 8),
                          (unsigned char)crc};
    bytes_put(b, c, 4);
}

/* A PNG whose IHDR declares w x h RGBA8, with a tiny (wrong) IDAT. */
static void forged_png(bytes *b, uint32_t w, uint32_t h)
{
    bytes_put(b, "\x89PNG\r\n\x1a\n", 8);
    unsigned char ihdr[13] = {(unsigned char)(w >> 24), (unsigned char)(w >> 16), (unsigned char)(w >> 8),
                              (unsigned char)w,         (unsigned char)(h >> 24), (unsigned char)(h >> 16),
                              (unsigned char)(h >> 8),  (unsigned char)h,         8, 6, 0, 0, 0};
    put_chunk(b, "IHDR", ihdr, 13);
    const unsigned char idat[] = {0x78, 0x9c, 0x63, 0x00, 0x00, 0x00, 0x01, 0x00, 0x01};
    put_chunk(b, "IDAT", idat, sizeof idat);
    put_chunk(b, "IEND", NULL, 0);
}

static void expect_failure(const void *data, size_t size, geo_status want, const char *needle)
{
    geo_image *im = (geo_image *)(uintptr_t)1;
    geo_status s = geo_image_decode(data, size, "bad.img", NULL, &im, NULL);
    if (s != want || im != NULL || !strstr(geo_last_error(), needle))
        fail_msg("status %d (want %d), image %p, message '%s' (want '%s')", (int)s, (int)want, (void *)im,
                 geo_last_error(), needle);
    assert_non_null(strstr(geo_last_error(), "bad.img"));
    print_message("  refused: %s\n", geo_last_error());
}

static void test_png_bad_input(void **state)
{
    (void)state;
    bytes b = {0};
    unsigned char expect[H][W][4];
    png_case pc = {PNG_COLOR_TYPE_RGBA, 8, false, false, false, false};
    make_png(&pc, &b, expect);
    /* Truncated anywhere: an error, never a half-filled image. */
    for (size_t cut = 0; cut + 12 < b.size; cut += cut < 64 ? 1 : 7) {
        geo_image *im = (geo_image *)(uintptr_t)1;
        geo_status s = geo_image_decode_png(b.data, cut, "cut.png", NULL, &im, NULL);
        assert_int_not_equal(s, GEO_OK);
        assert_null(im);
    }
    /* Wrong magic */
    b.data[1] = 'X';
    expect_failure(b.data, b.size, GEO_ERR_INVALID_DATA, "not a PNG or JPEG");
    geo_image *im;
    assert_int_equal(geo_image_decode_png(b.data, b.size, "x.png", NULL, &im, NULL), GEO_ERR_INVALID_DATA);
    assert_null(im);
    free(b.data);
    /* 0x0, too wide for a texture, and too large for the memory limit */
    bytes z = {0};
    forged_png(&z, 0, 0);
    expect_failure(z.data, z.size, GEO_ERR_INVALID_DATA, "PNG");
    free(z.data);
    bytes wide = {0};
    forged_png(&wide, 70000, 2);
    expect_failure(wide.data, wide.size, GEO_ERR_LIMIT, "70000x2");
    free(wide.data);
    bytes huge = {0};
    forged_png(&huge, 60000, 60000);
    expect_failure(huge.data, huge.size, GEO_ERR_LIMIT, "memory limit");
    free(huge.data);
    /* A lower limit refuses a small image too. */
    bytes small = {0};
    make_png(&pc, &small, expect);
    geo_image_decode_options o = geo_image_decode_options_default();
    o.memory_limit = 64;
    assert_int_equal(geo_image_decode(small.data, small.size, "small.png", &o, &im, NULL), GEO_ERR_LIMIT);
    assert_null(im);
    /* A forged IDAT under a good header: corrupt data, not a crash. */
    bytes bad = {0};
    forged_png(&bad, 16, 16);
    expect_failure(bad.data, bad.size, GEO_ERR_INVALID_DATA, "PNG");
    free(bad.data);
    /* Files: decoded from disk; a missing one is an I/O error. */
    char path[4096];
    test_tmp_path("image_test.png", path, sizeof path);
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    fwrite(small.data, 1, small.size, f);
    fclose(f);
    assert_geo_ok(geo_image_decode_file(path, NULL, &im, NULL));
    assert_memory_equal(geo_image_row(im, 3), expect[3], W * 4);
    geo_image_destroy(im);
    remove(path);
    assert_int_equal(geo_image_decode_file(path, NULL, &im, NULL), GEO_ERR_IO);
    assert_null(im);
    free(small.data);
}

#else

static void test_png_every_type(void **state)
{
    (void)state;
    print_message("skipped: built without libpng\n");
    skip();
}
static void test_png_16bit_rounding(void **state) { test_png_every_type(state); }
static void test_png_bad_input(void **state)
{
    (void)state;
    geo_image *im;
    assert_int_equal(geo_image_decode_png("\x89PNG\r\n\x1a\n", 8, "x.png", NULL, &im, NULL), GEO_ERR_UNSUPPORTED);
    skip();
}

#endif

#if defined(GEO_HAVE_JPEG)

static void make_jpeg(bytes *out, unsigned w, unsigned h, int components, const unsigned char rgb[3], int quality)
{
    struct jpeg_compress_struct c;
    struct jpeg_error_mgr err;
    c.err = jpeg_std_error(&err);
    jpeg_create_compress(&c);
    unsigned char *mem = NULL;
    unsigned long size = 0;
    jpeg_mem_dest(&c, &mem, &size);
    c.image_width = w;
    c.image_height = h;
    c.input_components = components;
    c.in_color_space = components == 1 ? JCS_GRAYSCALE : JCS_RGB;
    jpeg_set_defaults(&c);
    jpeg_set_quality(&c, quality, TRUE);
    jpeg_start_compress(&c, TRUE);
    unsigned char *row = malloc((size_t)w * 3);
    for (unsigned x = 0; x < w; x++)
        for (int k = 0; k < components; k++)
            row[x * (unsigned)components + (unsigned)k] = rgb[k];
    while (c.next_scanline < h)
        jpeg_write_scanlines(&c, &row, 1);
    jpeg_finish_compress(&c);
    jpeg_destroy_compress(&c);
    free(row);
    bytes_put(out, mem, size);
    free(mem);
}

static void check_flat(const geo_image *im, const unsigned char want[3], int tolerance)
{
    int worst = 0;
    for (uint32_t y = 0; y < im->height; y++) {
        const unsigned char *r = geo_image_row(im, y);
        for (uint32_t x = 0; x < im->width; x++) {
            for (int c = 0; c < 3; c++) {
                int d = abs((int)r[4 * x + c] - (int)want[c]);
                worst = d > worst ? d : worst;
            }
            assert_int_equal(r[4 * x + 3], 255);
        }
    }
    print_message("  flat JPEG: worst texel %d/255 off\n", worst);
    assert_true(worst <= tolerance);
}

static void test_jpeg_flat(void **state)
{
    (void)state;
    const unsigned char colour[3] = {200, 80, 30};
    bytes b = {0};
    make_jpeg(&b, 37, 21, 3, colour, 95);
    geo_image *im;
    geo_image_info info;
    assert_geo_ok(geo_image_decode(b.data, b.size, "flat.jpg", NULL, &im, &info));
    assert_int_equal(info.codec, GEO_IMAGE_CODEC_JPEG);
    assert_int_equal(im->width, 37);
    assert_int_equal(im->height, 21);
    assert_int_equal(info.channels, 3);
    assert_true(info.srgb);
    /* YCbCr rounding and 4:2:0 chroma of a flat colour: a few levels at most */
    check_flat(im, colour, 3);
    geo_image_destroy(im);
    free(b.data);
    const unsigned char grey[3] = {77, 77, 77};
    bytes g = {0};
    make_jpeg(&g, 16, 9, 1, grey, 90);
    assert_geo_ok(geo_image_decode_jpeg(g.data, g.size, "grey.jpg", NULL, &im, &info));
    assert_int_equal(info.channels, 1);
    check_flat(im, grey, 1);
    geo_image_destroy(im);
    free(g.data);
}

static void test_jpeg_bad_input(void **state)
{
    (void)state;
    const unsigned char colour[3] = {10, 200, 90};
    bytes b = {0};
    make_jpeg(&b, 64, 48, 3, colour, 90);
    /* Truncated anywhere (but the last two bytes, the EOI marker, which
     * carry no texels): an error, with no image. */
    for (size_t cut = 0; cut + 2 < b.size; cut += cut < 40 ? 1 : 5) {
        geo_image *im = (geo_image *)(uintptr_t)1;
        geo_status s = geo_image_decode_jpeg(b.data, cut, "cut.jpg", NULL, &im, NULL);
        if (s == GEO_OK)
            fail_msg("a JPEG cut to %zu of %zu bytes decoded", cut, b.size);
        assert_null(im);
    }
    /* A declared size over the memory limit, refused before decoding:
     * the SOF0 marker's height and width patched to 65000 x 65000. */
    bytes big = {0};
    bytes_put(&big, b.data, b.size);
    bool patched = false;
    for (size_t i = 2; i + 9 < big.size; i++)
        if (big.data[i] == 0xFF && big.data[i + 1] == 0xC0) {
            big.data[i + 5] = 0xFD, big.data[i + 6] = 0xE8; /* height 65000 */
            big.data[i + 7] = 0xFD, big.data[i + 8] = 0xE8; /* width 65000 */
            patched = true;
            break;
        }
    assert_true(patched);
    expect_failure(big.data, big.size, GEO_ERR_LIMIT, "memory limit");
    /* 0 x 0 */
    for (size_t i = 2; i + 9 < big.size; i++)
        if (big.data[i] == 0xFF && big.data[i + 1] == 0xC0) {
            memset(big.data + i + 5, 0, 4);
            break;
        }
    expect_failure(big.data, big.size, GEO_ERR_INVALID_DATA, "JPEG");
    free(big.data);
    /* Garbage after the SOI marker */
    unsigned char junk[64];
    for (size_t i = 0; i < sizeof junk; i++)
        junk[i] = (unsigned char)(i * 97 + 13);
    junk[0] = 0xFF, junk[1] = 0xD8, junk[2] = 0xFF;
    expect_failure(junk, sizeof junk, GEO_ERR_INVALID_DATA, "JPEG");
    free(b.data);
}

#else

static void test_jpeg_flat(void **state)
{
    (void)state;
    geo_image *im;
    assert_int_equal(geo_image_decode_jpeg("\xFF\xD8\xFF", 3, "x.jpg", NULL, &im, NULL), GEO_ERR_UNSUPPORTED);
    print_message("skipped: built without libjpeg\n");
    skip();
}
static void test_jpeg_bad_input(void **state) { test_jpeg_flat(state); }

#endif

static void test_codec_names(void **state)
{
    (void)state;
    assert_string_equal(geo_image_codec_name(GEO_IMAGE_CODEC_PNG), "png");
    assert_string_equal(geo_image_codec_name(GEO_IMAGE_CODEC_JPEG), "jpeg");
    assert_int_equal(geo_image_codec_of("\xFF\xD8\xFF\xE0", 4), GEO_IMAGE_CODEC_JPEG);
    assert_int_equal(geo_image_codec_of("\x89PNG\r\n\x1a\n", 8), GEO_IMAGE_CODEC_PNG);
    assert_int_equal(geo_image_codec_of("GIF89a", 6), GEO_IMAGE_CODEC_UNKNOWN);
    assert_int_equal(geo_image_codec_of("", 0), GEO_IMAGE_CODEC_UNKNOWN);
    geo_image *im;
    assert_int_equal(geo_image_decode("", 0, NULL, NULL, &im, NULL), GEO_ERR_INVALID_DATA);
    assert_null(im);
#if defined(GEO_HAVE_PNG)
    assert_true(geo_image_codec_available(GEO_IMAGE_CODEC_PNG));
#endif
#if defined(GEO_HAVE_JPEG)
    assert_true(geo_image_codec_available(GEO_IMAGE_CODEC_JPEG));
#endif
    assert_false(geo_image_codec_available(GEO_IMAGE_CODEC_UNKNOWN));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_codec_names),       cmocka_unit_test(test_png_every_type),
        cmocka_unit_test(test_png_16bit_rounding), cmocka_unit_test(test_png_bad_input),
        cmocka_unit_test(test_jpeg_flat),         cmocka_unit_test(test_jpeg_bad_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
