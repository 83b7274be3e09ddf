"""The constructs shaders are written with: void functions, out and inout parameters, globals
the functions change, uniforms, prototypes, precision statements and qualifiers.  Each program
computes the same pixels in clbl's three evaluators (the source interpreter, the IR's numpy
evaluator, the OpenCL render) as in Mesa GL compiling the same source."""

from __future__ import annotations

import numpy as np
import pytest

from clbl.bandlimit.transform import bandlimit
from clbl.export.forms import export_all
from clbl.export.validate import check_all
from clbl.ir.evaluate import evaluate_ir
from clbl.lang.conventions import SourceOptions
from clbl.lang.interp import evaluate
from clbl.shader import from_source
from clbl.testing.glharness import canvas_footprint, canvas_uv, clbl_pixels, gl_pixels

W, H = 24, 16
HEAD = "#version 330\nuniform vec2 u_resolution;\nuniform float u_time;\nout vec4 colour;\n"

PROGRAMS = {
    "out-and-inout": """
void split(vec2 p, out float a, inout float b)
{
    a = fract(p.x * 3.0);
    b = b * 0.5 + p.y;
}
void main()
{
    vec2 st = gl_FragCoord.xy / u_resolution;
    float a, b = 0.25;
    split(st, a, b);
    colour = vec4(a, b, 0.0, 1.0);
}""",
    "out-to-a-swizzle": """
void rot(vec2 p, out vec2 q) { q = vec2(-p.y, p.x); }
void main()
{
    vec3 c = vec3(0.0);
    rot(gl_FragCoord.xy / u_resolution, c.zx);
    colour = vec4(c, 1.0);
}""",
    "early-return-writes": """
void paint(vec2 st)
{
    if (st.x > 0.5) {
        colour = vec4(1.0, 0.2, 0.1, 1.0);
        return;
    }
    colour = vec4(0.0, st.y, 0.5, 1.0);
    if (st.y < 0.3)
        return;
    colour.b = 1.0;
}
void main() { paint(gl_FragCoord.xy / u_resolution); }""",
    "out-parameter-after-a-return": """
float band(float x, out float edge)
{
    edge = 0.0;
    if (x < 0.4)
        return 0.25;
    edge = smoothstep(0.4, 0.6, x);
    return 0.75;
}
void main()
{
    float e;
    float v = band(gl_FragCoord.x / u_resolution.x, e);
    colour = vec4(v, e, 0.0, 1.0);
}""",
    "globals-changed-by-helpers": """
float total = 0.0;
vec2 st;
void add(float w) { total += w * fract(st.x * 4.0 + w); }
void main()
{
    st = gl_FragCoord.xy / u_resolution;
    for (int i = 0; i < 3; i++)
        add(float(i) + 1.0);
    if (st.y > 0.5)
        add(0.5);
    colour = vec4(vec3(total / 7.0), 1.0);
}""",
    "a-callee-after-the-caller-returned": """
float hits = 0.0;
void count() { hits += 1.0; }
void visit(vec2 st)
{
    if (st.x < 0.25)
        return;
    count();
    if (st.y < 0.5)
        return;
    count();
}
void main()
{
    visit(gl_FragCoord.xy / u_resolution);
    colour = vec4(hits / 2.0, 0.0, 0.0, 1.0);
}""",
    "prototypes-precision-and-qualifiers": """
precision highp float;
highp float wave(const in float x);
void main()
{
    mediump vec2 st = gl_FragCoord.xy / u_resolution;
    colour = vec4(wave(st.x), wave(st.y + u_time), 0.0, 1.0);
}
highp float wave(const in float x) { return 0.5 + 0.5 * sin(6.2831853 * x); }""",
    "overloads": """
float wave(float x) { return 0.5 + 0.5 * sin(x); }
float wave(vec2 p) { return wave(p.x * 9.0) * wave(p.y * 7.0); }
vec3 wave(vec3 c, float k) { return c * k; }
void main()
{
    vec2 st = gl_FragCoord.xy / u_resolution;
    colour = vec4(wave(vec3(1.0, 0.5, 0.25), wave(st)), 1.0) + vec4(wave(1), 0.0, 0.0, 0.0);
}""",
    "a-global-initialized-from-uniforms": """
uniform float u_scale = 5.0;
float k = u_scale * 0.5 + 1.0;
void main()
{
    vec2 st = gl_FragCoord.xy / u_resolution;
    colour = vec4(step(0.5, fract(st * k)), 0.0, 1.0);
}""",
    "mat2-rotations-every-way": """
mat2 rot(float a)
{
    float c = cos(a), s = sin(a);
    return mat2(c, -s, s, c);
}
void main()
{
    vec2 st = gl_FragCoord.xy / u_resolution - 0.5;
    vec2 q = st * rot(u_time + 0.3);
    st = rot(0.7) * st;
    st *= rot(1.1);
    colour = vec4(fract(st * 4.0), fract(q.x * 3.0), 1.0);
}""",
    "matrix-constructors-and-columns": """
void main()
{
    vec2 st = gl_FragCoord.xy / u_resolution;
    mat2 a = mat2(vec4(st, 1.0 - st.y, 0.5));
    mat2 b = mat2(2.0);
    mat3 c = mat3(a);
    mat2 d = mat2(mat3(vec3(st, 1.0), vec3(0.25), vec3(0.0, 1.0, st.x)));
    mat4 e = mat4(vec4(st, 0.0, 1.0), vec4(1.0), vec4(st.yx, 2.0, 0.0), vec4(0.5));
    a[1] = a[1] * 0.5 + b[0];
    a[0].y = st.x * st.y;
    c[2][0] += a[1][1];
    float m = a[0][1] + c[2].x + d[1][1] + e[2].z * 0.1 + e[3][0];
    colour = vec4(fract(m * 3.0), a[1].x, c[1][1] * 0.5, 1.0);
}""",
    "matrix-arithmetic-and-builtins": """
void main()
{
    vec2 st = gl_FragCoord.xy / u_resolution;
    mat2 a = mat2(1.0 + st.x, st.y, -0.5, 2.0);
    mat2 b = mat2(0.3, 1.0, st.x - st.y, 0.7);
    mat2 p = a * b - b * a + a / 2.0 - 0.25 * b + (-a) * 0.1;
    mat2 inv = inverse(a);
    mat2 k = matrixCompMult(a, transpose(b)) + outerProduct(st, vec2(1.0, -2.0));
    vec2 v = inv * (a * st) + p * vec2(0.2) + k[1];
    colour = vec4(fract(v * 2.0), determinant(a) * 0.25, 1.0);
}""",
    "mat3-and-mat4": """
mat3 rotateZ(float a)
{
    float c = cos(a), s = sin(a);
    return mat3(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0);
}
void main()
{
    vec2 st = gl_FragCoord.xy / u_resolution;
    vec3 p = rotateZ(0.6) * vec3(st, 1.0);
    mat3 m = rotateZ(0.2) * rotateZ(st.x);
    mat3 n = inverse(m) * transpose(m);
    mat4 t = mat4(1.0);
    t[3] = vec4(0.25, -0.5, 0.0, 1.0);
    mat4 u = inverse(t * mat4(2.0)) * mat4(mat3(1.5));
    vec4 q = u * vec4(p, 1.0);
    colour = vec4(fract(p.xy * 3.0), fract(q.x + determinant(n) + determinant(u)), 1.0);
}""",
    "fbm-with-a-rotation-matrix": """
const mat2 m2 = mat2(1.6, 1.2, -1.2, 1.6);
float hash(vec2 p) { return fract(sin(dot(p, vec2(1.71, 2.37))) * 7.31); }
float noise(vec2 p)
{
    vec2 i = floor(p), f = fract(p);
    vec2 u = f * f * (3.0 - 2.0 * f);
    return mix(mix(hash(i), hash(i + vec2(1.0, 0.0)), u.x),
               mix(hash(i + vec2(0.0, 1.0)), hash(i + vec2(1.0)), u.x), u.y);
}
void main()
{
    vec2 p = gl_FragCoord.xy / u_resolution * 3.0;
    float f = 0.0, a = 0.5;
    for (int i = 0; i < 4; i++) {
        f += a * noise(p);
        p = m2 * p;
        a *= 0.5;
    }
    colour = vec4(vec3(f), 1.0);
}""",
    "indexing-by-constants-and-pixels": """
void main()
{
    vec2 st = gl_FragCoord.xy / u_resolution;
    vec3 c = vec3(0.2, 0.6, 0.9);
    mat3 m = mat3(vec3(1.0, 0.0, 0.0), vec3(0.0, 1.0, 0.5), vec3(0.3, 0.3, 1.0));
    int k = int(floor(st.x * 3.0));
    float sum = 0.0;
    for (int i = 0; i < 3; i++)
        sum += c[i] * m[i][2 - i];
    vec3 col = m[k] * c[k];
    c[1] = st.y;
    colour = vec4(col.x, sum * 0.5, c[1], 1.0);
}""",
    "matrix-equality-and-vector-equality": """
void main()
{
    vec2 st = gl_FragCoord.xy / u_resolution;
    vec2 cell = floor(st * 4.0);
    mat2 m = mat2(cell, cell.yx);
    bool diagonal = m == transpose(m);
    bool corner = cell == vec2(0.0) || cell != cell.yx;
    colour = vec4(diagonal ? 1.0 : 0.0, corner ? 0.5 : 0.0, 0.0, 1.0);
}""",
    "arrays-const-local-and-parameters": """
const vec3 palette[4] = vec3[4](vec3(0.9, 0.2, 0.1), vec3(0.1, 0.7, 0.3), vec3(0.2, 0.3, 0.9),
                                vec3(0.95, 0.9, 0.2));
const int N = 3;
float weights[N];
float blend(float w[3], vec3 x) { return w[0] * x.x + w[1] * x.y + w[2] * x.z; }
void bump(inout float v, float by) { v += by; }
void main()
{
    vec2 st = gl_FragCoord.xy / u_resolution;
    float radii[] = float[](0.1, 0.25, 0.4);
    vec2 centres[3];
    for (int i = 0; i < N; i++) {
        centres[i] = vec2(0.2 + 0.3 * float(i), 0.5);
        weights[i] = 1.0 / float(i + 1);
    }
    bump(weights[2], 0.5);
    float d = 1.0;
    for (int i = 0; i < 3; i++)
        d = min(d, length(st - centres[i]) - radii[i] * 0.5);
    int k = int(floor(fract(st.x * 2.0 + st.y) * 4.0));
    vec3 c = palette[k] * smoothstep(0.0, 0.02, d);
    colour = vec4(c * blend(weights, vec3(0.5, 0.3, 0.2)), 1.0);
}""",
    "array-elements-written-by-a-computed-index": """
void main()
{
    vec2 st = gl_FragCoord.xy / u_resolution;
    float bins[4] = float[4](0.0, 0.0, 0.0, 0.0);
    int at = int(st.x * 4.0);
    bins[at] = 1.0;
    bins[3 - at] += st.y;
    vec4 v = vec4(0.0);
    v[at] = 0.5;
    colour = vec4(bins[0] + bins[1] * 0.5, bins[2] + v.y, bins[3] + v[3], 1.0);
}""",
    "reflect-refract-faceforward-round": """
void main()
{
    vec2 st = gl_FragCoord.xy / u_resolution - 0.5;
    vec3 i = normalize(vec3(st, -1.0));
    vec3 n = normalize(vec3(0.3, st.y, 1.0));
    vec3 r = reflect(i, n);
    vec3 t = refract(i, n, 1.0 / 1.33);
    vec3 tir = refract(i, n, 2.5 + st.x * 4.0);
    vec3 f = faceforward(n, i, vec3(st.x, 0.2, -1.0));
    float s = reflect(st.x, 0.6) + refract(st.y, 1.0, 0.9);
    float k = round(st.x * 7.0) / 7.0 + roundEven(st.y * 5.0) * 0.1 + round(2.5) + round(-1.5);
    colour = vec4(r.xy * 0.5 + t.z + tir.x, f.x + s + k * 0.1, 1.0);
}""",
    "break-out-of-an-escape-time-loop": """
void main()
{
    vec2 c = (gl_FragCoord.xy / u_resolution - vec2(0.7, 0.5)) * 2.5;
    vec2 z = vec2(0.0);
    float n = 0.0;
    for (int i = 0; i < 24; i++) {
        z = mat2(z, -z.y, z.x) * z + c;  // the complex square as a matrix
        if (dot(z, z) > 4.0)
            break;
        n += 1.0;
    }
    colour = vec4(vec3(n / 24.0), 1.0);
}""",
    "continue-nested-loops-and-helpers": """
float hits = 0.0;
void count(float w) { hits += w; }
void main()
{
    vec2 st = gl_FragCoord.xy / u_resolution;
    float acc = 0.0;
    for (int i = 0; i < 6; i++) {
        if (i == 2)
            continue;
        for (int j = 0; j < 4; j++) {
            float d = fract(st.x * float(i + 1) + st.y * float(j));
            if (d < 0.2)
                continue;
            if (d > 0.9) {
                count(0.5);
                break;
            }
            acc += d * 0.05;
            count(0.1);
        }
        if (acc > 0.6 + st.y)
            break;
        count(0.2);
    }
    colour = vec4(acc, hits * 0.1, 0.0, 1.0);
}""",
    "break-and-return-in-a-helper": """
float first_band(vec2 p, out int which)
{
    which = -1;
    for (int k = 0; k < 5; k++) {
        float edge = 0.15 * float(k + 1);
        if (p.x < edge) {
            which = k;
            if (p.y > 0.8)
                return 1.0;
            break;
        }
    }
    return which >= 0 ? float(which) / 5.0 : 0.0;
}
void main()
{
    int k;
    float v = first_band(gl_FragCoord.xy / u_resolution, k);
    colour = vec4(v, float(k) * 0.2, 0.0, 1.0);
}""",
    "integer-hashes-uint-ivec-bits": """
uint pcg(uint v)
{
    uint state = v * 747796405u + 2891336453u;
    uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}
float hash21(ivec2 p)
{
    uvec2 q = uvec2(p) * uvec2(1597334673u, 3812015801u);
    uint n = (q.x ^ q.y) * 1597334673u;
    return float(n) * (1.0 / float(0xffffffffu));
}
void main()
{
    vec2 st = gl_FragCoord.xy / u_resolution;
    ivec2 cell = ivec2(floor(st * 8.0));
    int k = cell.x * 3 + (cell.y << 2) - (cell.x & 1) + (~cell.y & 5) % 7 - 0x7fffffff * 3;
    uint h = pcg(uint(k) + 17u);
    h ^= h << 13;
    h >>= 3u;
    h |= uint(cell.y) << 28;
    float v = hash21(cell + ivec2(2, -3));
    float b = uintBitsToFloat((h >> 9) | 0x3f800000u) - 1.0;
    int m = floatBitsToInt(st.x) >> 20;
    colour = vec4(v, b, float(m & 255) / 255.0, 1.0);
}""",
    "int-vectors-arithmetic-and-swizzles": """
void main()
{
    vec2 st = gl_FragCoord.xy / u_resolution;
    ivec3 c = ivec3(ivec2(st * vec2(7.0, 5.0)), 3);
    ivec3 d = c * 2 + c.zyx + ivec3(1);
    d.xy %= 4;
    uvec2 u = uvec2(d.xz) + uvec2(c[1]);
    u = (u << uvec2(1u, 2u)) ^ (u >> 1u);
    bvec2 odd = equal(u & 1u, uvec2(1u));
    int neg = -c.x / 2 + (-7) / 2;
    vec3 f = vec3(d) / 10.0;
    colour = vec4(f.xy, float(u.x % 16u) / 16.0 + (odd.y ? 0.5 : 0.0) + float(neg) * 0.01, 1.0);
}""",
    "structs-nested-in-arrays-and-parameters": """
struct Circle { vec2 centre; float radius; vec3 tint; };
struct Hit { bool inside; float d; Circle c; };
const Circle C0 = Circle(vec2(0.3, 0.4), 0.2, vec3(1.0, 0.3, 0.1));
Hit probe(Circle c, vec2 p)
{
    Hit h;
    h.d = length(p - c.centre) - c.radius;
    h.inside = h.d < 0.0;
    h.c = c;
    return h;
}
void grow(inout Circle c, float by) { c.radius += by; }
void main()
{
    vec2 st = gl_FragCoord.xy / u_resolution;
    Circle cs[2] = Circle[2](C0, Circle(vec2(0.7, 0.6), 0.15, vec3(0.2, 0.5, 1.0)));
    cs[1].centre.x -= 0.05;
    grow(cs[0], 0.02 * st.y);
    vec3 col = vec3(0.1);
    for (int i = 0; i < 2; i++) {
        Hit h = probe(cs[i], st);
        if (h.inside)
            col = h.c.tint * (0.5 + 0.5 * fract(h.d * 20.0));
    }
    int k = int(st.x * 2.0);
    col += cs[k].tint * 0.1;
    colour = vec4(col, 1.0);
}""",
    "a-struct-declared-with-its-variable": """
struct Light { vec3 colour; float power; } key;
void main()
{
    vec2 st = gl_FragCoord.xy / u_resolution;
    key.colour = vec3(st, 0.5);
    key.power = 2.0 * st.x;
    Light fill = key;
    fill.colour.rg *= 0.5;
    colour = vec4(key.colour * key.power - fill.colour, 1.0);
}""",
    "switch-with-fallthrough-and-default": """
float tone(uint code)
{
    switch (code & 3u) {
    case 0u: return 0.2;
    case 2u: return 0.6;
    }
    return 0.9;
}
void main()
{
    vec2 st = gl_FragCoord.xy / u_resolution;
    int k = int(floor(st.x * 6.0)) - 1;
    float v = 0.0, w = 1.0;
    switch (k) {
    case -1:
        v = 0.1;
        break;
    case 1:
    case 2:
        v = 0.5;
        if (st.y > 0.5)
            break;
    case 3:
        v += 0.25;
        for (int i = 0; i < 3; i++) {
            if (i == 1) continue;
            w -= 0.2;
        }
        break;
    default:
        w = 0.3;
    case 7:
        v += st.y;
    }
    switch (k) { }
    colour = vec4(v, w, tone(uint(k + 9)), 1.0);
}""",
    "integer-vector-builtins-and-mix-by-bools": """
void main()
{
    vec2 st = gl_FragCoord.xy / u_resolution;
    ivec2 c = ivec2(floor(st * vec2(6.0, 4.0))) - 3;
    ivec2 a = abs(c);
    ivec2 m = min(a, ivec2(2)) + max(c, 0) + clamp(c, -1, 1) * sign(c);
    uvec2 u = uvec2(a) * 2654435761u;
    uint k = min(u.x >> 28u, u.y >> 28u) + max(7u, u.x & 3u) + clamp(u.y >> 30u, 1u, 2u);
    vec3 col = mix(vec3(0.2, 0.3, 0.4), vec3(0.9), bvec3(a.x > 1, a.y > 0, st.x > 0.5));
    float f = mix(0.1, 0.7, st.y > 0.5);
    colour = vec4(float(m.x + m.y) * 0.1 + col.x * 0.2, col.y * float(k) * 0.05, col.z, f);
}""",
    "branches-on-a-uniform-int": """
uniform int u_mode = 1;
uniform bool u_flag = true;
void main()
{
    vec2 st = gl_FragCoord.xy / u_resolution;
    float v = 0.25;
    if (u_mode == 1)
        v = st.x;
    colour = vec4(v, u_mode > 3 ? 1.0 : 0.0, float(u_mode == 0) + (u_flag ? 0.5 : 0.0), 1.0);
}""",
    "for-loops-as-people-write-them": """
uniform int u_octaves = 4;
void main()
{
    vec2 st = gl_FragCoord.xy / u_resolution;
    float v = 0.0, amp = 0.5;
    for (int i = 0; i < u_octaves; i++) {  // a bound a uniform gives
        v += amp * fract(st.x * float(i + 1) * 3.0);
        amp *= 0.5;
    }
    float j;
    for (j = 0.0; j < 3.0; j += 1.0)  // the counter declared before the loop
        v += 0.01 * j;
    vec2 z = vec2(0.0), c = st * 2.0 - 1.0;
    float n = 0.0;
    for (; ++n <= 16.0 && dot(z, z) < 4.0; )  // golfed: no init, the step in the condition
        z = vec2(z.x * z.x - z.y * z.y, 2.0 * z.x * z.y) + c;
    int k = 0, seen = 0;
    for (;;) {
        k += 3;
        if (k > 10) break;
    }
    float w = 0.0;
    for (int m = 0; m < 6 && w < 0.35; m++, seen++) {  // a comma in the step, a continue
        if (m == 2) continue;
        w += 0.1;
    }
    int post = seen++ * 2 + --k;
    colour = vec4(v * 0.5, n / 17.0, float(k) * 0.05 + w + j * 0.01, float(post + seen) * 0.02);
}""",
    "isnan-and-isinf": """
void main()
{
    vec2 st = gl_FragCoord.xy / u_resolution;
    float a = log(st.x - 0.5);
    float b = (st.y > 0.5 ? 1e30 : 1.0) * (1e20 * st.x);
    bvec2 n = isnan(vec2(a, sqrt(st.y - 0.3)));
    colour = vec4(n.x ? 0.25 : 0.0, isinf(b) ? 0.5 : 0.0,
                  any(isnan(vec3(a))) ? 0.125 : float(n.y), 1.0);
}""",
    "while-and-do-loops": """
void main()
{
    vec2 c = 2.5 * gl_FragCoord.xy / u_resolution - vec2(1.75, 1.25), z = vec2(0.0);
    int n = 0;
    while (dot(z, z) < 4.0 && n < 6) {
        z = vec2(z.x * z.x - z.y * z.y, 2.0 * z.x * z.y) + c;
        n++;
    }
    float acc = 0.0;
    int k = 0;
    do {
        acc += fract(c.x * float(k + 1));
        k += 2;
        if (acc > 1.5)
            continue;
        acc *= 0.9;
    } while (k < 7);
    int j = 10;
    while (j > 0) j -= 3;
    colour = vec4(float(n) / 6.0, acc * 0.3, float(j + 2) * 0.25, 1.0);
}""",
    "assignments-inside-expressions": """
void main()
{
    vec4 o = vec4(0.0);
    vec2 r, q = gl_FragCoord.xy;
    q = 3.0 * (q + q - (r = u_resolution)) / r.y;
    float a, b;
    a = b = 0.25 * q.x;
    q = fract(q += vec2(0.1, 0.2)) - 0.5;
    o += 0.05 / (0.01 + dot(r = q * 1.5, r)) - o;
    o.g = (a += 1.0) * 0.2 + b;
    colour = vec4(o.rgb, 1.0);
}""",
    "bool-vectors-and-their-builtins": """
void main()
{
    vec2 st = gl_FragCoord.xy / u_resolution;
    vec2 g = fract(st * 3.0);
    bvec2 inside = lessThan(abs(g - 0.5), vec2(0.3, 0.2));
    bvec3 far = greaterThanEqual(vec3(st, 0.5), vec3(0.5));
    bvec2 edge = not(inside);
    bvec4 mixed = bvec4(inside, far.xz);
    mixed.y = st.x > st.y;
    bool any_edge = any(edge) && !all(bvec2(far.x, true));
    vec2 lit = vec2(inside) * 0.5 + vec2(equal(floor(st * 3.0), vec2(1.0)));
    bvec2 same = notEqual(g, g.yx);
    colour = vec4(lit, any_edge ? 1.0 : float(mixed.w) * 0.5,
                  all(same) == any(lessThanEqual(st, vec2(0.2))) ? 1.0 : 0.0);
}""",
    "a-counter-the-body-steps-too": """
void main()
{
    vec2 st = gl_FragCoord.xy / u_resolution;
    float v = 0.0;
    for (int i = 0; i < 12; i++) {
        if (st.x > 0.5 && i % 4 == 0) i++;
        v += 0.05 * float(i);
        if (st.y > 0.7) i += 2;
    }
    colour = vec4(v * 0.1, st, 1.0);
}""",
    "equality-of-structs-and-arrays": """
struct Tile { ivec2 cell; float tint[2]; };
Tile tile_at(vec2 p)
{
    return Tile(ivec2(floor(p * 3.0)), float[2](step(0.5, fract(p.x * 3.0)), 0.25));
}
void main()
{
    vec2 st = gl_FragCoord.xy / u_resolution;
    Tile a = tile_at(st);
    Tile b = tile_at(st.yx);
    float w[3] = float[3](st.x, 0.5, 1.0);
    float v[3] = float[3](st.y, 0.5, 1.0);
    bool same_tile = a == b;
    bool other = a != Tile(ivec2(1, 1), float[2](0.0, 0.25));
    colour = vec4(same_tile ? 1.0 : 0.2, other ? 0.7 : 0.1, w == v ? 1.0 : 0.0, 1.0);
}""",
    # loops of more iterations than clbl.ir.elaborate.UNROLL_LIMITS[0] stay loops
    "a-long-escape-loop-stays-a-loop": """
void main()
{
    vec2 p = (2.0 * gl_FragCoord.xy - u_resolution) / u_resolution.y;
    vec2 c = vec2(-0.75, 0.1) + p * 1.2;
    vec2 z = vec2(0.0);
    float n = 0.0;
    for (int i = 0; i < 150; i++) {
        z = vec2(z.x * z.x - z.y * z.y, 2.0 * z.x * z.y) + c;
        if (dot(z, z) > 16.0) break;
        n += 1.0;
    }
    colour = vec4(n / 150.0, fract(n * 0.1), clamp(dot(z, z) * 0.05, 0.0, 1.0), 1.0);
}""",
    "a-long-march-that-returns-from-inside-its-loop": """
struct Hit { float t; int steps; };
float scene(vec2 p) { return min(length(p - vec2(0.3, 0.2)) - 0.25, abs(p.y + 0.4) - 0.05); }
Hit march(vec2 ro, vec2 rd)
{
    Hit h = Hit(0.0, 0);
    for (int i = 0; i < 90; ++i) {
        float d = scene(ro + rd * h.t);
        if (d < 0.002) return h;
        h.t += d;
        h.steps++;
        if (h.t > 3.0) break;
    }
    h.t = -1.0;
    return h;
}
void main()
{
    vec2 st = gl_FragCoord.xy / u_resolution;
    float a = (st.x - 0.5) * 2.0;
    Hit h = march(vec2(-1.2, st.y - 0.5), normalize(vec2(1.0, 0.4 * a)));
    int s = 0;
    for (int k = 0; k < 70; k++) {
        if (k % 7 == 3) continue;
        s += (k * 13 + h.steps) % 5;
    }
    colour = vec4(h.t < 0.0 ? 0.0 : fract(h.t * 3.0), float(h.steps) / 90.0, float(s % 256) / 255.0,
                  1.0);
}""",
}


@pytest.fixture(scope="module")
def gl_context():
    import moderngl

    ctx = moderngl.create_standalone_context(backend="egl")
    yield ctx
    ctx.release()


@pytest.mark.parametrize("name", sorted(PROGRAMS))
def test_every_evaluator_agrees_with_gl(name, gl_context):
    text = HEAD + PROGRAMS[name]
    shader = from_source(text, f"{name}.frag", SourceOptions(canvas=(W, H)))
    assert shader.source.convention == "glsl"
    got = clbl_pixels(shader, W, H)
    want = gl_pixels(shader, text, W, H, ctx=gl_context)
    np.testing.assert_allclose(got, want, atol=1e-3)
    # the source interpreter and the IR's numpy evaluator, on the same pixels
    ys, xs = np.mgrid[0:H, 0:W] + 0.5
    inputs = {"uv": canvas_uv(shader, xs.ravel() / W, ys.ravel() / H),
              "time": np.full(W * H, 2.0, np.float32)}
    interp = np.asarray(evaluate(shader.checked, inputs)).reshape(H, W, -1)
    ir = np.asarray(evaluate_ir(shader.root, inputs)).reshape(H, W, -1)
    np.testing.assert_allclose(interp, want, atol=1e-3)
    np.testing.assert_allclose(ir, want, atol=1e-3)


def test_writes_after_a_return_that_every_pixel_took_are_dead_code():
    shader = from_source(HEAD + "void main() { colour = vec4(1.0); return; colour = vec4(0.0); }",
                         "dead.frag")
    assert shader.source.alpha == 1.0
    from clbl.ir.elaborate import constant_value

    assert constant_value(shader.root) == (1.0, 1.0, 1.0)


HLSL_NAMED = """
float2x2 spin(half a) { return float2x2(cos(a), sin(a), -sin(a), cos(a)); }
void main()
{
    float2 st = gl_FragCoord.xy / u_resolution;
    float3 c = float3(fract(spin(0.5) * st * 3.0), 0.25);
    half4 o = half4(c, 1.0);
    colour = o;
}"""


def test_hlsl_type_names_are_the_glsl_types(gl_context):
    """float2/float3/half4/float2x2 (HLSL's, in Unity's and Cg's shaders) are vec2/vec3/vec4/
    mat2: the same IR as the GLSL spelling, drawn as GL draws that spelling."""
    glsl = HLSL_NAMED
    for hlsl, ours in (("float2x2", "mat2"), ("float2", "vec2"), ("float3", "vec3"),
                       ("half4", "vec4"), ("half", "float")):
        glsl = glsl.replace(hlsl, ours)
    named = from_source(HEAD + HLSL_NAMED, "hlsl-names.frag", SourceOptions(canvas=(W, H)))
    plain = from_source(HEAD + glsl, "glsl-names.frag", SourceOptions(canvas=(W, H)))
    assert named.root == plain.root
    np.testing.assert_allclose(clbl_pixels(named, W, H),
                               gl_pixels(plain, HEAD + glsl, W, H, ctx=gl_context), atol=1e-3)


@pytest.mark.parametrize("name", ["integer-hashes-uint-ivec-bits",
                                  "int-vectors-arithmetic-and-swizzles", "mat3-and-mat4",
                                  "bool-vectors-and-their-builtins",
                                  "break-out-of-an-escape-time-loop", "hand-antialiased",
                                  "switch-with-fallthrough-and-default", "isnan-and-isinf",
                                  "integer-vector-builtins-and-mix-by-bools",
                                  "assignments-inside-expressions",
                                  "for-loops-as-people-write-them",
                                  "a-long-escape-loop-stays-a-loop", "equality-of-structs-and-arrays",
                                  "a-long-march-that-returns-from-inside-its-loop"])
def test_exports_of_the_new_constructs_validate_in_every_target(name):
    """As it is and band-limited, each target's compiler accepts the export (glslang for GLSL
    and HLSL, naga for WGSL): integers, bit operations and bitcasts print in every target."""
    text = HAND_ANTIALIASED if name == "hand-antialiased" else PROGRAMS[name]
    shader = from_source(HEAD + text, f"{name}.frag", SourceOptions(canvas=(W, H)))
    for root in (shader.root, bandlimit(shader.root, "all", "gauss").root):
        files = export_all(root, f"{name}: by clbl", ("source", "glsl", "hlsl", "wgsl"),
                           shader.source)
        checked = check_all(files, shader.source)
        assert any("HLSL" in c for c in checked) and any("WGSL" in c for c in checked)


HAND_ANTIALIASED = """
float aastep(float threshold, float value)
{
    float afwidth = 0.7 * length(vec2(dFdx(value), dFdy(value)));
    return smoothstep(threshold - afwidth, threshold + afwidth, value);
}
void main()
{
    vec2 st = gl_FragCoord.xy / u_resolution;
    float d = length(st - vec2(0.5, 0.4)) * 6.0;
    float w = fwidth(d);
    float disc = smoothstep(w, -w, d - 2.0);
    float band = aastep(0.3, st.x * st.x + 0.5 * st.y);
    colour = vec4(disc, band, w * 10.0, 1.0);
}"""


def test_dfdx_dfdy_fwidth_are_the_footprint_through_the_program(gl_context):
    """A shader that antialiases by hand (an fwidth-sized smoothstep, lygia's aastep) runs with
    derivatives clbl computes (the derivative through the program times the pixel's step):
    what GL draws with its 2×2-quad differences, within their difference from the derivative
    at the pixel (a few percent on these smooth arguments)."""
    w, h = 48, 32
    text = HEAD + HAND_ANTIALIASED
    shader = from_source(text, "aa.frag", SourceOptions(canvas=(w, h)))
    got = clbl_pixels(shader, w, h)
    want = gl_pixels(shader, text, w, h, ctx=gl_context)
    assert np.abs(got[..., :2] - want[..., :2]).max() < 0.05  # the hand-antialiased edges
    width, gl_width = got[..., 2] / 10.0, want[..., 2] / 10.0
    off = np.abs(width / gl_width - 1.0)  # (largest at the cone's tip, where d has a kink)
    assert np.median(off) < 0.05 and np.percentile(off, 95) < 0.15
    ys, xs = np.mgrid[0:h, 0:w] + 0.5
    inputs = {"uv": canvas_uv(shader, xs.ravel() / w, ys.ravel() / h),
              "time": np.full(w * h, 2.0, np.float32),
              "sigma": canvas_footprint(shader, w, h, w * h)}
    np.testing.assert_allclose(evaluate_ir(shader.root, inputs).reshape(got.shape), got,
                               atol=1e-4)
