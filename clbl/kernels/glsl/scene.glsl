/* clbl's scene in GLSL: the ground plane z = 0, or a sphere or hyperboloid filling the frame
 * (docs/geometry.md), under clbl's pinhole camera,
 * texture coordinates and the analytic footprint at a pixel.  Mirrors
 * clbl/kernels/scene.cl (and clbl/scene/camera.py) term for term, so a GL
 * render of an exported shader can be compared with the OpenCL render.
 * clbl_cam holds camera_params() (32 floats); pixel coordinates are clbl's:
 * x right, y down, pixel centres at i + 0.5. */
#ifndef CLBL_SCENE_GLSL
#define CLBL_SCENE_GLSL

uniform float clbl_cam[32];

vec3 clbl_ray(vec2 p)
{
    float a = (p.x - 0.5 * clbl_cam[13]) * clbl_cam[12];
    float b = (0.5 * clbl_cam[14] - p.y) * clbl_cam[12];
    vec3 d;
    d.x = clbl_cam[3] + a * clbl_cam[6] + b * clbl_cam[9];
    d.y = clbl_cam[4] + a * clbl_cam[7] + b * clbl_cam[10];
    d.z = (p.y - clbl_cam[24]) * clbl_cam[25];  /* accurate near the horizon */
    return d;
}

vec2 clbl_to_uv(vec2 q)
{
    float co = clbl_cam[16], si = clbl_cam[17], sc = clbl_cam[15];
    return sc * vec2(co * q.x - si * q.y, si * q.x + co * q.y);
}

/* The view's quadric q(P') = m0 x'^2 + y'^2 + z'^2 = r^2 about clbl_cam[29..31] (camera.py
 * _intersect): whether ray d hits it, at t, local point P' = O + t d. */
float clbl_m0() { return clbl_cam[26] == 1.0 ? 1.0 : -1.0; }

bool clbl_quadric_hit(vec3 d, out float t, out vec3 p)
{
    vec3 o = vec3(clbl_cam[0], clbl_cam[1], clbl_cam[2])
           - vec3(clbl_cam[29], clbl_cam[30], clbl_cam[31]);
    vec3 m = vec3(clbl_m0(), 1.0, 1.0);
    float a = dot(m * d, d), b = dot(m * o, d), c0 = clbl_cam[28];
    float disc = b * b - a * c0;
    float den = sqrt(max(disc, 0.0)) - b;
    bool hit = disc >= 0.0 && den > 0.0;
    t = hit ? c0 / den : 0.0;
    p = o + t * d;
    return hit;
}

/* The quadric's chart at local point p and its gradients in P (camera.py _chart). */
vec2 clbl_quadric_chart(vec3 p, out vec3 gu, out vec3 gv)
{
    float r = clbl_cam[27];
    vec3 f = vec3(clbl_cam[3], clbl_cam[4], clbl_cam[5]);
    vec3 u = vec3(clbl_cam[9], clbl_cam[10], clbl_cam[11]);
    float a = dot(p, u), b = -dot(p, f);
    float rho2 = max(a * a + b * b, 1e-30);
    gv = (b * u + a * f) * (r / rho2);
    float v0 = r * atan(a, b);
    if (clbl_cam[26] == 2.0) {  /* hyperboloid */
        gu = vec3(1.0, 0.0, 0.0);
        return vec2(p.x, v0);
    }
    float rho = sqrt(rho2), w = r / (rho2 + p.x * p.x);
    gu = vec3(rho * w, -p.x / rho * p.y * w, -p.x / rho * p.z * w);
    return vec2(r * atan(p.x, rho), v0);
}

/* uv, position and normal at pixel p; false where the ray misses the surface (sky). */
bool clbl_scene(vec2 p, out vec2 uv, out vec3 position, out vec3 normal)
{
    vec3 d = clbl_ray(p);
    vec2 offset = vec2(clbl_cam[18], clbl_cam[19]);
    if (clbl_cam[26] != 0.0) {
        float t;
        vec3 q, gu, gv;
        bool hit = clbl_quadric_hit(d, t, q);
        uv = hit ? clbl_to_uv(clbl_quadric_chart(q, gu, gv)) + offset : vec2(0.0);
        position = hit ? q + vec3(clbl_cam[29], clbl_cam[30], clbl_cam[31]) : vec3(0.0);
        normal = hit ? normalize(vec3(clbl_m0(), 1.0, 1.0) * q) : vec3(0.0);
        return hit;
    }
    bool hit = d.z < 0.0;
    float dz = hit ? d.z : -1.0;
    float t = -clbl_cam[2] / dz;
    vec2 q = vec2(clbl_cam[0] + t * d.x, clbl_cam[1] + t * d.y);
    uv = hit ? clbl_to_uv(q) + offset : vec2(0.0);
    position = hit ? vec3(q, 0.0) : vec3(0.0);
    normal = hit ? vec3(0.0, 0.0, 1.0) : vec3(0.0);
    return hit;
}

/* The rows (js, jt) of the analytic Jacobian d(s,t)/d(x,y), the filter's y extent scaled
 * by ky; false for a miss. */
bool clbl_jacobian(vec2 p, float ky, out vec2 js, out vec2 jt)
{
    vec3 d = clbl_ray(p);
    float k = clbl_cam[12];
    bool hit;
    if (clbl_cam[26] != 0.0) {
        /* implicit: dt = -t grad q . dD / grad q . D (camera.py jacobian) */
        float t;
        vec3 q, gu, gv;
        hit = clbl_quadric_hit(d, t, q);
        clbl_quadric_chart(q, gu, gv);
        vec3 g = vec3(clbl_m0(), 1.0, 1.0) * q;
        float along = hit ? dot(g, d) : -1.0;
        for (int i = 0; i < 2; ++i) {
            int base = i == 0 ? 6 : 9;
            float sgn = i == 0 ? k : -k;
            vec3 dd = sgn * vec3(clbl_cam[base], clbl_cam[base + 1], clbl_cam[base + 2]);
            vec3 dp = (-t * dot(g, dd) / along) * d + t * dd;
            vec2 j = clbl_to_uv(vec2(dot(gu, dp), dot(gv, dp)));
            js[i] = j.x;
            jt[i] = j.y;
        }
    } else {
        hit = d.z < 0.0;
        float dz = hit ? d.z : -1.0;
        float height = clbl_cam[2];
        float t = -height / dz;
        for (int i = 0; i < 2; ++i) {
            int base = i == 0 ? 6 : 9;
            float sgn = i == 0 ? k : -k;
            vec3 dd = sgn * vec3(clbl_cam[base], clbl_cam[base + 1], clbl_cam[base + 2]);
            float dt = height * dd.z / (dz * dz);
            vec2 j = clbl_to_uv(vec2(dt * d.x + t * dd.x, dt * d.y + t * dd.y));
            js[i] = j.x;
            jt[i] = j.y;
        }
    }
    js[1] *= ky;
    jt[1] *= ky;
    return hit;
}

/* (sigma_s, sigma_t) = sigma_px * |rows of the Jacobian|. */
vec2 clbl_footprint_y(vec2 p, float sigma_px, float ky)
{
    vec2 js, jt;
    return clbl_jacobian(p, ky, js, jt) ? sigma_px * vec2(length(js), length(jt)) : vec2(0.0);
}

/* The covariance's cross term Sigma_st = sigma_px^2 js . jt. */
float clbl_footprint_cross_y(vec2 p, float sigma_px, float ky)
{
    vec2 js, jt;
    return clbl_jacobian(p, ky, js, jt) ? sigma_px * sigma_px * dot(js, jt) : 0.0;
}

vec2 clbl_footprint(vec2 p, float sigma_px) { return clbl_footprint_y(p, sigma_px, 1.0); }

#endif /* CLBL_SCENE_GLSL */
