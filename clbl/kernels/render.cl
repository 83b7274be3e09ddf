/* clbl render harness.  Before this file the program defines the lane types
 * (lanef, lanei, CLBL_LANES, CLBL_LANE_IDS, CLBL_VLOAD, CLBL_VSTORE,
 * CLBL_ANY, convert_lanef), CLBL_CHANNELS, the prelude, scene.cl and
 *     void clbl_shade(const lanef *in, __global const float *params, lanef *out);
 * Inputs ``in`` follow clbl.codegen.opencl.INPUT_LAYOUT.
 *
 * Outputs are planar: out[((view * CLBL_CHANNELS) + c) * npad + pixel], with
 * npad the pixel count rounded up to a multiple of CLBL_LANES. */

#define CLBL_BACKGROUND 0.0f

/* Scene inputs and footprint for one lane group of continuous pixel positions;
 * ky scales the pixel filter's extent in y for the footprint. */
void clbl_inputs_y(__global const float *cam, lanef x, lanef y, float sigma_px, lanef ky,
                   int l1, lanef *in, lanei *hit)
{
    lanef time;
    /* slots: CLBL_IN_* from clbl/scene/inputs.py */
    clbl_scene(cam, x, y, &in[CLBL_IN_UV], &in[CLBL_IN_UV + 1], &in[CLBL_IN_POSITION],
               &in[CLBL_IN_NORMAL], &in[CLBL_IN_VIEW_DIR], &in[CLBL_IN_LIGHT_DIR], &time, hit);
    in[CLBL_IN_TIME] = time;
#if CLBL_USES_FOOTPRINT
    /* (sigma and sigma_st are adjacent slots: clbl/scene/inputs.py) */
    clbl_footprint_y(cam, x, y, sigma_px, ky, l1, &in[CLBL_IN_SIGMA]);
#else
    /* a shader that never reads it: no Jacobian */
    in[CLBL_IN_SIGMA] = in[CLBL_IN_SIGMA + 1] = in[CLBL_IN_SIGMA_ST] = (lanef)(0.0f);
#endif
}

void clbl_inputs(__global const float *cam, lanef x, lanef y, float sigma_px, int l1,
                 lanef *in, lanei *hit)
{
    clbl_inputs_y(cam, x, y, sigma_px, (lanef)(1.0f), l1, in, hit);
}

/* The lanes whose row lies in the horizon band, given their depths u. */
lanei clbl_band(lanef u)
{
    return isless(u, (lanef)(CLBL_BAND_BELOW)) & isgreater(u, (lanef)(-CLBL_BAND_ABOVE));
}

/* One shading sample at (x, y) into o, background where it misses the plane. */
void clbl_sample(__global const float *cam, __global const float *params, lanef x, lanef y,
                 float sigma_px, int l1, lanef *o)
{
    lanef in[CLBL_NIN];
    lanei hit;
    clbl_inputs(cam, x, y, sigma_px, l1, in, &hit);
    clbl_shade(in, params, o);
    for (int c = 0; c < CLBL_CHANNELS; ++c)
        o[c] = select((lanef)(CLBL_BACKGROUND), o[c], hit);
}

/* One shading sample at pixel centres (x, y) into o, background where the centre misses the
 * plane.  With coverage, pixels in the horizon band are integrated over depth strata
 * instead (scene.cl explains): for band-limited shaders, whose one sample is meant to stand
 * for the whole pixel filter.  A lane group may mix pixels in the band with others (the
 * population kernel shades a scattered subset of pixels; a row's end wraps to the next):
 * those others take the one sample, as where no lane is in the band, since the strata stop
 * some 40 filter widths into the plane. */
void clbl_pixel(__global const float *cam, __global const float *params, lanef x, lanef y,
                float sigma_px, int l1, int coverage, lanef *o)
{
    float2 h = clbl_horizon(cam, sigma_px);
    lanef u = (y - h.x) * h.y;
    lanei band = clbl_band(u);
    if (!coverage || !CLBL_ANY(band)) {
        clbl_sample(cam, params, x, y, sigma_px, l1, o);
        return;
    }
    lanef in[CLBL_NIN];
    lanei hit;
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
    if (CLBL_ANY(!band)) {
        lanef one[CLBL_CHANNELS];
        clbl_sample(cam, params, x, y, sigma_px, l1, one);
        for (int c = 0; c < CLBL_CHANNELS; ++c)
            o[c] = select(one[c], o[c], band);
    }
}

/* Pixel centres of the lane group ``group`` (consecutive pixels, row-major). */
void clbl_group_centres(int group, int width, lanef *x, lanef *y)
{
    int base = group * CLBL_LANES;
    if (width >= CLBL_LANES) {  /* one scalar division per lane group; a row ends once */
        lanei col = (lanei)(base % width) + CLBL_LANE_IDS;
        lanei wrap = col >= (lanei)(width);
        *x = convert_lanef(select(col, col - width, wrap)) + 0.5f;
        *y = convert_lanef(select((lanei)(base / width), (lanei)(base / width + 1), wrap)) + 0.5f;
    } else {
        lanei pix = (lanei)(base) + CLBL_LANE_IDS;
        *x = convert_lanef(pix % width) + 0.5f;
        *y = convert_lanef(pix / width) + 0.5f;
    }
}

__kernel void clbl_render_1spp(__global const float *cams, __global const float *params,
                               int width, int height, int npad, float sigma_px, int l1,
                               int coverage, __global float *out)
{
    int group = get_global_id(0), view = get_global_id(1);
    lanef x, y;
    clbl_group_centres(group, width, &x, &y);
    lanef o[CLBL_CHANNELS];
    clbl_pixel(cams + view * CLBL_CAM_STRIDE, params, x, y, sigma_px, l1, coverage, o);
    for (int c = 0; c < CLBL_CHANNELS; ++c)
        CLBL_VSTORE(o[c], group, out + (view * CLBL_CHANNELS + c) * npad);
}

/* Sampling modes: CLBL_SS_*, the codes of clbl.scene.sampling.MODES (clbl/scene/header.py). */

/* The random mode's uniforms of sample k of the lanes' pixels, whose hashes
 * are h (sampling.random_uniforms); the hash is scalar uint, so lanes are
 * visited one by one through their scalar elements. */
void clbl_random_uniforms(const uint *h, int k, lanef *u1, lanef *u2)
{
    float *a = (float *)u1, *b = (float *)u2;
    for (int l = 0; l < CLBL_LANES; ++l) {
        uint h1 = clbl_pcg(h[l] + (uint)k);
        a[l] = (float)(h1 >> 8) * 5.9604644775390625e-08f;
        b[l] = (float)(clbl_pcg(h1) >> 8) * 5.9604644775390625e-08f;
    }
}

/* n samples of the Gaussian pixel filter per pixel; lanes are pixels, as in
 * clbl_render_1spp, and the loop runs over samples, so a sample costs what a
 * one-sample pixel does plus its offset.  pattern holds n values a then n
 * values b: uniforms u1, u2 (sampling.sample_pattern) in the shift mode,
 * shifted per pixel by (sx, sy) from clbl_hash(seed, pixel) as in
 * sampling.pixel_shifts, then Box-Muller; offsets dx, dy in pixels
 * (sampling.host_offsets) in the rotate mode, rotated per pixel by the
 * direction of (sx, sy) - 1/2 (sampling.pixel_rotations), and in the fixed
 * mode as they are.  The random mode ignores the pattern. */
__kernel void clbl_render_ss(__global const float *cams, __global const float *params,
                             int width, int height, int npad, float sigma_px, int l1,
                             __global const float *pattern, int n, uint seed, int mode,
                             __global float *out)
{
    int group = get_global_id(0), view = get_global_id(1);
    __global const float *cam = cams + view * CLBL_CAM_STRIDE;
    lanef cx, cy;
    clbl_group_centres(group, width, &cx, &cy);
    uint h[CLBL_LANES];
    lanef sx, sy, co = (lanef)(1.0f), si = (lanef)(0.0f);
    {
        float *px = (float *)&sx, *py = (float *)&sy;
        for (int l = 0; l < CLBL_LANES; ++l) {
            h[l] = clbl_hash(seed, (uint)(group * CLBL_LANES + l));
            px[l] = (float)(h[l] >> 8) * 5.9604644775390625e-08f;
            py[l] = (float)(clbl_pcg(h[l]) >> 8) * 5.9604644775390625e-08f;
        }
    }
    if (mode == CLBL_SS_ROTATE) {  /* no trigonometry per pixel */
        lanef vx = sx - 0.5f, vy = sy - 0.5f, r2 = vx * vx + vy * vy;
        lanei ok = isgreater(r2, (lanef)(1e-12f));
        lanef inv = 1.0f / sqrt(select((lanef)(1.0f), r2, ok));
        co = select((lanef)(1.0f), vx * inv, ok);
        si = select((lanef)(0.0f), vy * inv, ok);
    }
    lanef acc[CLBL_CHANNELS];
    for (int c = 0; c < CLBL_CHANNELS; ++c)
        acc[c] = (lanef)(0.0f);
    for (int k = 0; k < n; ++k) {
        float a = pattern[k], b = pattern[n + k];
        lanef dx, dy;
        if (mode == CLBL_SS_ROTATE || mode == CLBL_SS_FIXED) {
            dx = co * a - si * b;
            dy = si * a + co * b;
        } else {
            lanef u1, u2;
            if (mode == CLBL_SS_RANDOM) {
                clbl_random_uniforms(h, k, &u1, &u2);
            } else {
                u1 = a + sx;
                u2 = b + sy;
                u1 = select(u1, u1 - 1.0f, isgreaterequal(u1, (lanef)(1.0f)));
                u2 = select(u2, u2 - 1.0f, isgreaterequal(u2, (lanef)(1.0f)));
            }
            clbl_gauss_offset(u1, u2, sigma_px, &dx, &dy);
        }
        lanef in[CLBL_NIN], o[CLBL_CHANNELS];
        lanei hit;
        clbl_inputs(cam, cx + dx, cy + dy, sigma_px, l1, in, &hit);
        clbl_shade(in, params, o);
        for (int c = 0; c < CLBL_CHANNELS; ++c)
            acc[c] += select((lanef)(CLBL_BACKGROUND), o[c], hit);
    }
    for (int c = 0; c < CLBL_CHANNELS; ++c)
        CLBL_VSTORE(acc[c] / (float)n, group, out + (view * CLBL_CHANNELS + c) * npad);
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
