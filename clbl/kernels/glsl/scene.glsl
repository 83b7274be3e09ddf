/* clbl's scene in GLSL: the ground plane z = 0, or a sphere or hyperboloid filling the frame
 * (docs/geometry.md), under clbl's pinhole camera,
 * texture coordinates and the analytic footprint at a pixel.  Mirrors
 * clbl/kernels/scene.cl (and clbl/scene/camera.py) term for term, so a GL
 * render of an exported shader can be compared with the OpenCL render.
 * clbl_cam holds camera_params() (CLBL_CAM_STRIDE floats, in the CLBL_CAM_* slots
 * that clbl/scene/header.py writes before this file); pixel coordinates are clbl's:
 * x right, y down, pixel centres at i + 0.5. */
#ifndef CLBL_SCENE_GLSL
#define CLBL_SCENE_GLSL

uniform float clbl_cam[CLBL_CAM_STRIDE];

/* the three floats of camera slot ``at`` (CLBL_CAM_*: clbl/scene/header.py) */
vec3 clbl_cam3(int at) { return vec3(clbl_cam[at], clbl_cam[at + 1], clbl_cam[at + 2]); }

vec3 clbl_ray(vec2 p)
{
    float a = (p.x - 0.5 * clbl_cam[CLBL_CAM_W]) * clbl_cam[CLBL_CAM_K];
    float b = (0.5 * clbl_cam[CLBL_CAM_H] - p.y) * clbl_cam[CLBL_CAM_K];
    vec3 d;
    d.x = clbl_cam[CLBL_CAM_F] + a * clbl_cam[CLBL_CAM_R] + b * clbl_cam[CLBL_CAM_U];
    d.y = clbl_cam[CLBL_CAM_F + 1] + a * clbl_cam[CLBL_CAM_R + 1] + b * clbl_cam[CLBL_CAM_U + 1];
    d.z = (p.y - clbl_cam[CLBL_CAM_HORIZON]) * clbl_cam[CLBL_CAM_DZDY];  /* accurate near the horizon */
    return d;
}

vec2 clbl_to_uv(vec2 q)
{
    float co = clbl_cam[CLBL_CAM_COS], si = clbl_cam[CLBL_CAM_SIN], sc = clbl_cam[CLBL_CAM_SCALE];
    return sc * vec2(co * q.x - si * q.y, si * q.x + co * q.y);
}

/* The view's quadric q(P') = m0 x'^2 + y'^2 + z'^2 = r^2 about the CLBL_CAM_CENTRE slots (camera.py
 * _intersect): whether ray d hits it, at t, local point P' = O + t d. */
float clbl_m0() { return clbl_cam[CLBL_CAM_GEOMETRY] == float(CLBL_GEO_SPHERE) ? 1.0 : -1.0; }

bool clbl_quadric_hit(vec3 d, out float t, out vec3 p)
{
    vec3 o = clbl_cam3(CLBL_CAM_POS)
           - clbl_cam3(CLBL_CAM_CENTRE);
    vec3 m = vec3(clbl_m0(), 1.0, 1.0);
    float a = dot(m * d, d), b = dot(m * o, d), c0 = clbl_cam[CLBL_CAM_C0];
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
    float r = clbl_cam[CLBL_CAM_RADIUS];
    vec3 f = clbl_cam3(CLBL_CAM_F);
    vec3 u = clbl_cam3(CLBL_CAM_U);
    float a = dot(p, u), b = -dot(p, f);
    float rho2 = max(a * a + b * b, 1e-30);
    gv = (b * u + a * f) * (r / rho2);
    float v0 = r * atan(a, b);
    if (clbl_cam[CLBL_CAM_GEOMETRY] == float(CLBL_GEO_HYPERBOLOID)) {  /* hyperboloid */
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
    vec2 offset = vec2(clbl_cam[CLBL_CAM_OFFSET], clbl_cam[CLBL_CAM_OFFSET + 1]);
    if (clbl_cam[CLBL_CAM_GEOMETRY] != float(CLBL_GEO_PLANE)) {
        float t;
        vec3 q, gu, gv;
        bool hit = clbl_quadric_hit(d, t, q);
        uv = hit ? clbl_to_uv(clbl_quadric_chart(q, gu, gv)) + offset : vec2(0.0);
        position = hit ? q + clbl_cam3(CLBL_CAM_CENTRE) : vec3(0.0);
        normal = hit ? normalize(vec3(clbl_m0(), 1.0, 1.0) * q) : vec3(0.0);
        return hit;
    }
    bool hit = d.z < 0.0;
    float dz = hit ? d.z : -1.0;
    float t = -clbl_cam[CLBL_CAM_POS + 2] / dz;
    vec2 q = vec2(clbl_cam[CLBL_CAM_POS] + t * d.x, clbl_cam[CLBL_CAM_POS + 1] + t * d.y);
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
    float k = clbl_cam[CLBL_CAM_K];
    bool hit;
    if (clbl_cam[CLBL_CAM_GEOMETRY] != float(CLBL_GEO_PLANE)) {
        /* implicit: dt = -t grad q . dD / grad q . D (camera.py jacobian) */
        float t;
        vec3 q, gu, gv;
        hit = clbl_quadric_hit(d, t, q);
        clbl_quadric_chart(q, gu, gv);
        vec3 g = vec3(clbl_m0(), 1.0, 1.0) * q;
        float along = hit ? dot(g, d) : -1.0;
        for (int i = 0; i < 2; ++i) {
            int base = i == 0 ? CLBL_CAM_R : CLBL_CAM_U;
            float sgn = i == 0 ? k : -k;
            vec3 dd = sgn * clbl_cam3(base);
            vec3 dp = (-t * dot(g, dd) / along) * d + t * dd;
            vec2 j = clbl_to_uv(vec2(dot(gu, dp), dot(gv, dp)));
            js[i] = j.x;
            jt[i] = j.y;
        }
    } else {
        hit = d.z < 0.0;
        float dz = hit ? d.z : -1.0;
        float height = clbl_cam[CLBL_CAM_POS + 2];
        float t = -height / dz;
        for (int i = 0; i < 2; ++i) {
            int base = i == 0 ? CLBL_CAM_R : CLBL_CAM_U;
            float sgn = i == 0 ? k : -k;
            vec3 dd = sgn * clbl_cam3(base);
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
