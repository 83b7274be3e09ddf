/* clbl render harness.  Before this file the program defines the lane types
 * (lanef, lanei, CLBL_LANES, CLBL_LANE_IDS, CLBL_VLOAD, CLBL_VSTORE,
 * CLBL_HSUM, convert_lanef), CLBL_CHANNELS, the prelude, scene.cl and
 *     void clbl_shade(const lanef *in, __global const float *params, lanef *out);
 * Inputs ``in`` follow clbl.codegen.opencl.INPUT_LAYOUT.
 *
 * Outputs are planar: out[((view * CLBL_CHANNELS) + c) * npad + pixel], with
 * npad the pixel count rounded up to a multiple of CLBL_LANES. */

#define CLBL_NIN 17
#define CLBL_CAM_STRIDE 32
#define CLBL_BACKGROUND 0.0f

/* Scene inputs and footprint for one lane group of continuous pixel positions;
 * ky scales the pixel filter's extent in y for the footprint. */
void clbl_inputs_y(__global const float *cam, lanef x, lanef y, float sigma_px, lanef ky,
                   int l1, lanef *in, lanei *hit)
{
    lanef time;
    clbl_scene(cam, x, y, &in[0], &in[1], &in[2], &in[5], &in[11], &in[8], &time, hit);
    in[14] = time;
    clbl_footprint_y(cam, x, y, sigma_px, ky, l1, &in[15], &in[16]);
}

void clbl_inputs(__global const float *cam, lanef x, lanef y, float sigma_px, int l1,
                 lanef *in, lanei *hit)
{
    clbl_inputs_y(cam, x, y, sigma_px, (lanef)(1.0f), l1, in, hit);
}

/* Whether any lane's row lies in the horizon band. */
int clbl_in_band(lanef u)
{
    /* (any() would test sign bits, which scalar comparisons do not set) */
    lanef in = select((lanef)(0.0f), (lanef)(1.0f),
                      isless(u, (lanef)(CLBL_BAND_BELOW)) & isgreater(u, (lanef)(-CLBL_BAND_ABOVE)));
    return CLBL_HSUM(in) != 0.0f;
}

/* One shading sample at pixel centres (x, y) into o, background where the
 * centre misses the plane.  With coverage, rows in the horizon band are
 * integrated over depth strata instead (scene.cl explains): for band-limited
 * shaders, whose one sample is meant to stand for the whole pixel filter. */
void clbl_pixel(__global const float *cam, __global const float *params, lanef x, lanef y,
                float sigma_px, int l1, int coverage, lanef *o)
{
    lanef in[CLBL_NIN];
    lanei hit;
    lanef u = clbl_horizon_depth(cam, y, sigma_px);
    if (!coverage || !clbl_in_band(u)) {
        clbl_inputs(cam, x, y, sigma_px, l1, in, &hit);
        clbl_shade(in, params, o);
        for (int c = 0; c < CLBL_CHANNELS; ++c)
            o[c] = select((lanef)(CLBL_BACKGROUND), o[c], hit);
        return;
    }
    lanef mass = (lanef)(0.0f), ok[CLBL_CHANNELS];
    for (int c = 0; c < CLBL_CHANNELS; ++c)
        o[c] = (lanef)(0.0f);
    for (int k = 0; k < CLBL_STRATA; ++k) {
        lanef yk, sdk;
        lanef m = clbl_stratum(cam, u, sigma_px, k, &yk, &sdk);
        clbl_inputs_y(cam, x, yk, sigma_px, sdk, l1, in, &hit);
        clbl_shade(in, params, ok);
        for (int c = 0; c < CLBL_CHANNELS; ++c)
            o[c] += select((lanef)(0.0f), m * ok[c], hit);
        mass += select((lanef)(0.0f), m, hit);
    }
    for (int c = 0; c < CLBL_CHANNELS; ++c)
        o[c] += (1.0f - mass) * CLBL_BACKGROUND;
}

__kernel void clbl_render_1spp(__global const float *cams, __global const float *params,
                               int width, int height, int npad, float sigma_px, int l1,
                               int coverage, __global float *out)
{
    int group = get_global_id(0), view = get_global_id(1);
    lanei pix = (lanei)(group * CLBL_LANES) + CLBL_LANE_IDS;
    lanef x = convert_lanef(pix % width) + 0.5f;
    lanef y = convert_lanef(pix / width) + 0.5f;
    lanef o[CLBL_CHANNELS];
    clbl_pixel(cams + view * CLBL_CAM_STRIDE, params, x, y, sigma_px, l1, coverage, o);
    for (int c = 0; c < CLBL_CHANNELS; ++c)
        CLBL_VSTORE(o[c], group, out + (view * CLBL_CHANNELS + c) * npad);
}

/* n samples of the Gaussian pixel filter per pixel; lanes are samples of one
 * pixel.  pattern holds n u1 values then n u2 values (sampling.sample_pattern),
 * shifted per pixel by clbl_hash(seed, pixel) as in sampling.pixel_shifts. */
__kernel void clbl_render_ss(__global const float *cams, __global const float *params,
                             int width, int height, int npad, float sigma_px, int l1,
                             __global const float *pattern, int n, uint seed,
                             __global float *out)
{
    int pix = get_global_id(0), view = get_global_id(1);
    if (pix >= width * height)
        return;
    __global const float *cam = cams + view * CLBL_CAM_STRIDE;
    uint h = clbl_hash(seed, (uint)pix);
    float sx = (float)(h >> 8) * 5.9604644775390625e-08f;
    float sy = (float)(clbl_pcg(h) >> 8) * 5.9604644775390625e-08f;
    float cx = (float)(pix % width) + 0.5f, cy = (float)(pix / width) + 0.5f;
    lanef acc[CLBL_CHANNELS];
    for (int c = 0; c < CLBL_CHANNELS; ++c)
        acc[c] = (lanef)(0.0f);
    for (int k = 0; k < n; k += CLBL_LANES) {
        lanei valid = (lanei)(k) + CLBL_LANE_IDS < (lanei)(n);
        int g = k / CLBL_LANES;
        lanef u1 = CLBL_VLOAD(g, pattern) + sx, u2 = CLBL_VLOAD(g, pattern + n) + sy;
        u1 = select(u1, u1 - 1.0f, isgreaterequal(u1, (lanef)(1.0f)));
        u2 = select(u2, u2 - 1.0f, isgreaterequal(u2, (lanef)(1.0f)));
        lanef dx, dy;
        clbl_gauss_offset(u1, u2, sigma_px, &dx, &dy);
        lanef in[CLBL_NIN], o[CLBL_CHANNELS];
        lanei hit;
        clbl_inputs(cam, cx + dx, cy + dy, sigma_px, l1, in, &hit);
        clbl_shade(in, params, o);
        for (int c = 0; c < CLBL_CHANNELS; ++c)
            acc[c] += select((lanef)(0.0f), select((lanef)(CLBL_BACKGROUND), o[c], hit), valid);
    }
    for (int c = 0; c < CLBL_CHANNELS; ++c)
        out[(view * CLBL_CHANNELS + c) * npad + pix] = CLBL_HSUM(acc[c]) / (float)n;
}

/* The shader on given inputs (planar, CLBL_NIN planes of npad floats): the
 * oracle tests compare this with the numpy interpreter on identical inputs. */
__kernel void clbl_eval(__global const float *inputs, __global const float *params, int npad,
                        __global float *out)
{
    int group = get_global_id(0);
    lanef in[CLBL_NIN], o[CLBL_CHANNELS];
    for (int i = 0; i < CLBL_NIN; ++i)
        in[i] = CLBL_VLOAD(group, inputs + i * npad);
    clbl_shade(in, params, o);
    for (int c = 0; c < CLBL_CHANNELS; ++c)
        CLBL_VSTORE(o[c], group, out + c * npad);
}

/* A population of variants of one shader, one sample per pixel centre, on a
 * subset of the pixels (``pixels``, padded to a multiple of CLBL_LANES): the
 * search trains at the full resolution on a fraction of the pixels.  The third
 * launch dimension is the individual, whose parameters (node mask and width
 * coefficients) start at params + individual * stride.  Output:
 * out[((individual * views + view) * CLBL_CHANNELS + c) * npad + k]. */
__kernel void clbl_render_population(__global const float *cams, __global const float *params,
                                     int stride, int width, __global const int *pixels,
                                     int npad, float sigma_px, int l1, int coverage,
                                     __global float *out)
{
    int group = get_global_id(0), view = get_global_id(1), ind = get_global_id(2);
    int views = get_global_size(1);
    lanei pix = CLBL_VLOADI(group, pixels);
    lanef x = convert_lanef(pix % width) + 0.5f;
    lanef y = convert_lanef(pix / width) + 0.5f;
    lanef o[CLBL_CHANNELS];
    clbl_pixel(cams + view * CLBL_CAM_STRIDE, params + ind * stride, x, y, sigma_px, l1,
               coverage, o);
    for (int c = 0; c < CLBL_CHANNELS; ++c)
        CLBL_VSTORE(o[c], group, out + ((ind * views + view) * CLBL_CHANNELS + c) * npad);
}
