/* libFuzzer target: the JPEG texture decoder on arbitrary bytes. A decoded
 * image is read whole, so a texel left unwritten shows up under MSan and a
 * wrong size under ASan. */
#include <stdint.h>
#include <stdlib.h>

#include "geo/image.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    /* Within the fuzzer's memory: 64 MiB of texels at most. */
    geo_image_decode_options o = {.memory_limit = 64u << 20};
    geo_image *im = NULL;
    if (geo_image_decode_jpeg(data, size, "fuzz.jpg", &o, &im, NULL) == GEO_OK) {
        unsigned sum = 0;
        for (uint32_t y = 0; y < im->height; y++) {
            const uint8_t *row = geo_image_row(im, y);
            for (size_t x = 0; x < (size_t)im->width * 4; x++)
                sum += row[x];
        }
        if (im->channels != 4 || im->type != GEO_PIXEL_U8 || sum == UINT32_MAX)
            abort();
        geo_image_destroy(im);
    } else if (im) {
        abort(); /* a failed decode hands out no image */
    }
    return 0;
}
